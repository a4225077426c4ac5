"""The map for rviz (p3dx_sokoban/map_view.py): the legend beside the map, and the view of one
run: its robots' displays only, the camera on its map."""
import os

import yaml

from p3dx_sokoban.map_view import legend_lines, view_config
from pelea.sokoban import read_map
from support import ROOT

TWO_ROBOTS = "##########\n#@  $  . #\n#@       #\n##########"


def base():
    with open(os.path.join(ROOT, "rviz", "p3dx_sokoban.rviz")) as f:
        return yaml.safe_load(f)


def display_names(config):
    return [d["Name"] for d in config["Visualization Manager"]["Displays"]]


def test_the_view_has_the_runs_robots_only():
    grid = read_map(TWO_ROBOTS)
    names = display_names(view_config(base(), [n for n, _ in grid.players], grid))
    assert any("player_01" in n for n in names) and any("player_02" in n for n in names)
    assert not any("player_03" in n for n in names)
    # the displays of the map, the truth, the legend and tf stay
    for kept in ("Sokoban floor (/map)", "Legend (/map_legend)", "TF"):
        assert kept in names
    assert len(display_names(base())) - len(names) == 2      # player_03's two displays


def test_the_camera_is_on_the_map_and_it_fills_the_window():
    grid = read_map(TWO_ROBOTS)                    # 10 x 4 cells: x 0..4.5 m, y 0..-1.5 m
    view = view_config(base(), ["player-01"], grid, window=(880, 680))[
        "Visualization Manager"]["Views"]["Current"]
    assert view["Class"] == "rviz/TopDownOrtho"
    assert view["X"] == 4.5 / 2                    # centred on the map's columns
    legend_bottom = legend_lines(grid)[-1][1]
    assert legend_bottom < view["Y"] < 0.0         # between the map's top and its legend
    # the whole of it within the window: half the window either side of the centre
    half_width_m, half_height_m = 880 / 2 / view["Scale"], 680 / 2 / view["Scale"]
    assert view["X"] - half_width_m <= -0.25 and view["X"] + half_width_m >= 4.75
    assert view["Y"] + half_height_m >= 0.25 and view["Y"] - half_height_m <= legend_bottom
    bigger = read_map("\n".join(["#" * 30] + ["#" + " " * 28 + "#"] * 20 + ["#" * 30]))
    smaller_scale = view_config(base(), [], bigger)["Visualization Manager"]["Views"][
        "Current"]["Scale"]
    assert smaller_scale < view["Scale"]


def test_the_legend_sits_under_the_map():
    grid = read_map(TWO_ROBOTS)
    lines = legend_lines(grid)
    assert len(lines) == 3 and all(y < -1.5 - 0.25 for _, y, _ in lines)
    assert [y for _, y, _ in lines] == sorted((y for _, y, _ in lines), reverse=True)
    assert any("goal" in text for _, _, text in lines)
