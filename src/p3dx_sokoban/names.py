"""Robot names: PDDL calls a robot player-01; ROS graph names allow no '-', so its namespace,
frames and pty are player_01."""


def ros_name(name):
    """'player-01' -> 'player_01' (a ROS name is already fine)."""
    return name.strip("/").replace("-", "_")


def pddl_name(name):
    """'player_01' -> 'player-01'."""
    return name.strip("/").replace("_", "-")
