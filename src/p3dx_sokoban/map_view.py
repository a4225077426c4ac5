"""The map for rviz, pure: the Sokoban floor as an occupancy grid, and where each robot's odom
frame sits in the map frame (its start cell's centre, facing +x, as LowToHigh assumes)."""
from pelea.sokoban import cell_centre

WALL, FLOOR, GOAL = 100, 0, 30       # occupancy values (rviz shows goals light grey)


def occupancy(grid, size=0.5):
    """(width, height, origin_x, origin_y, data) of a nav_msgs/OccupancyGrid: row-major from
    the lower-left corner, x then y. Rows of the map run along -y."""
    width, height = grid.columns, grid.rows
    origin_x = -size / 2
    origin_y = -(height - 1) * size - size / 2
    data = []
    for j in range(height):                  # j = 0 is the bottom row of the map
        row = height - j
        for i in range(width):
            cell = (i + 1, row)
            if cell not in grid.floor:
                data.append(WALL)
            elif cell in grid.goals:
                data.append(GOAL)
            else:
                data.append(FLOOR)
    return width, height, origin_x, origin_y, data


def odom_origins(grid, size=0.5):
    """{player: (x, y, yaw)} of each robot's odom frame in the map frame."""
    return {name: cell_centre(cell, size) + (0.0,) for name, cell in grid.players}
