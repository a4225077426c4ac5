"""The map for rviz, pure: the Sokoban floor as an occupancy grid, where each robot's odom
frame sits in the map frame (its start cell's centre, facing +x, as LowToHigh assumes), the
legend, and the rviz configuration that fits one run."""
from pelea.sokoban import cell_centre
from p3dx_sokoban.names import ros_name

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


# What the colours of the view mean (map_frames publishes it under the map, /map_legend).
LEGEND = ("robot: red cylinder (its true pose); axes: its odometry and its estimate",
          "stone, big box: orange cube, green when on its goal",
          "floor: light grey; goal cell: darker grey; wall: black")
LEGEND_LINE = 0.3          # m between the legend's lines


def legend_lines(grid, size=0.5):
    """[(x, y, text)] of the legend: centred under the map, top down (a text marker is
    centred on its position)."""
    x = (grid.columns - 1) * size / 2
    top = -(grid.rows - 0.5) * size - 0.3
    return [(x, top - i * LEGEND_LINE, text) for i, text in enumerate(LEGEND)]


def view_config(base, players, grid, size=0.5, window=(880, 680)):
    """The rviz configuration of one run (a dict, rviz's YAML), from the package's: only the
    displays of the run's robots (a display named after a robot the run does not have is
    left out), and the top-down camera centred on the map and its legend, scaled so that
    both fill about window pixels (rviz's 3D view in its default window)."""
    from copy import deepcopy
    config = deepcopy(base)
    robots = {ros_name(p) for p in players}
    manager = config["Visualization Manager"]
    manager["Displays"] = [d for d in manager["Displays"]
                           if not (_robot_of(d.get("Name", "")) - robots)]
    legend_bottom = legend_lines(grid, size)[-1][1] - 0.2
    width_m = max(grid.columns * size, 6.0) + 0.5          # the legend's lines are ~6 m
    top = size / 2 + 0.25
    height_m = top - legend_bottom
    view = manager["Views"]["Current"]
    view["X"] = (grid.columns - 1) * size / 2
    view["Y"] = (top + legend_bottom) / 2
    view["Scale"] = round(min(window[0] / width_m, window[1] / height_m), 1)
    return config


def _robot_of(display_name):
    """The robots (ROS names) a display's name is about: 'player_01 odometry' -> {player_01}."""
    return {w for w in display_name.replace("/", " ").split() if w.startswith("player_")}
