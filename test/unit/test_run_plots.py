"""The pictures of a run (p3dx_sokoban/run_plots.py): Monitoring's timed lines read into a
timeline; both PNGs drawn, of the expected size and not blank."""
from p3dx_sokoban import run_plots
from pelea.sokoban import cell_centre, read_map

MAP = "#######\n#@ $ .#\n#@    #\n#######"

EVENTS = [
    (10.0, "[M1] plan (3 actions, 0.4 s):"),
    (11.0, "[M1] action 1 of 3: (move player-01 pos-2-2 pos-3-2 dir-right)"),
    (11.1, "[M1]     low level: player-01 advance 0.50 m (action 1)"),
    (13.0, "[M1]     action 1 done"),
    (13.1, "[M1] action 2 of 3: (push-to-goal player-01 stone-01 pos-3-2 pos-4-2 pos-5-2 "
           "dir-right)"),
    (13.2, "[M1]     low level: player-01 turn left, player-02 turn right (action 2)"),
    (14.0, "[M1]     low level: player-01 advance 0.50 m (action 2)"),
    (16.0, "[M1]     action 2: the world is not as expected: missing (at stone-01 pos-5-2)"),
    (16.5, "[M1] replan 1 from the observed state (the world is not as expected)"),
    # the new plan numbers its actions from 1 again
    (16.8, "[M1] plan (1 actions, 0.3 s):"),
    (17.0, "[M1] action 1 of 1: (move player-02 pos-2-3 pos-3-3 dir-right)"),
    (19.0, "[M1]     action 1 done"),
    (19.2, "[M1] the goals hold: execution finished"),
    (19.3, "[PLAYER-01] STOP"),
]


def test_a_run_of_actions_in_one_advance_is_one_bar():
    line = run_plots.timeline([
        (1.0, "[M1] action 1 of 3: (move player-01 pos-2-2 pos-3-2 dir-right)"),
        (1.0, "[M1] action 2 of 3: (move player-01 pos-3-2 pos-4-2 dir-right) (in one run "
              "with action 1)"),
        (1.1, "[M1]     low level: player-01 advance 1.00 m (action 1)"),
        (5.0, "[M1]     action 1 done"),
        (5.0, "[M1]     action 2 done"),
        (5.1, "[M1] action 3 of 3: (move player-01 pos-4-2 pos-4-3 dir-down)"),
        (7.0, "[M1]     action 3 done")])
    assert [a.index for a in line.actions] == [1, 3]
    run = line.actions[0]
    assert run.text == ("(move player-01 pos-2-2 pos-3-2 dir-right) "
                        "(move player-01 pos-3-2 pos-4-2 dir-right)")
    assert (run.start, run.end, run.ok, run.moves) == (1.0, 5.0, True,
                                                       [(1.1, "player-01", "advance")])
    assert run.number == "1-2" and line.actions[1].number == "3"


def test_monitorings_lines_make_the_timeline():
    line = run_plots.timeline(EVENTS)
    # the replan's action 1 is a bar of its own: the first plan's action 1 stays
    assert [a.index for a in line.actions] == [1, 2, 1]
    first, second, third = line.actions
    assert (first.start, first.end, first.ok, first.robots) == (11.0, 13.0, True, ["player-01"])
    assert second.ok is False and second.end == 16.0
    assert second.robots == ["player-01", "player-02"]       # player-02 turned in it
    assert second.moves == [(13.2, "player-01", "turn"), (13.2, "player-02", "turn"),
                            (14.0, "player-01", "advance")]
    assert third.robots == ["player-02"] and (third.start, third.end) == (17.0, 19.0)
    assert line.replans == [(16.5, "the world is not as expected")]
    assert (line.start, line.end) == (11.0, 19.2)
    assert line.robots == ["player-01", "player-02"]


def test_tracks_keep_a_point_per_centimetre():
    tracks = run_plots.Tracks(min_step=0.01)
    for i in range(101):                       # 10 cm in 1 mm steps
        tracks.add_robot("player-01", "truth", i * 0.001, 0.0)
    points = tracks.as_dict()["robots"]["player-01"]["truth"]
    assert 10 <= len(points) <= 11 and points[0] == (0.0, 0.0)
    assert all(b[0] - a[0] > 0.0099 for a, b in zip(points, points[1:]))


def read_png(path):
    import matplotlib.image as mpimg
    return mpimg.imread(path)


def off_white(pixel):
    return sum(abs(v - 1.0) for v in pixel[:3]) > 0.05


def pixels_off_background(path):
    """How many pixels differ from the white background, and the image's shape."""
    image = read_png(path)
    return int(((abs(image[:, :, :3] - 1.0)).sum(axis=2) > 0.05).sum()), image.shape


def test_both_pictures_are_drawn_and_not_blank(tmp_path):
    grid = read_map(MAP)
    tracks = run_plots.Tracks()
    for i in range(50):
        x = 0.5 + i * 0.01
        tracks.add_robot("player-01", "truth", x, -0.5)
        tracks.add_robot("player-01", "odometry", x, -0.5 - 0.001 * i)
        tracks.add_robot("player-01", "estimate", x + 0.002, -0.5)
        tracks.add_box("stone-01", "stone", x + 0.5, -0.5)
    drawn = run_plots.plot_trajectories(str(tmp_path / "trajectories.png"), grid, cell_centre,
                                        tracks.as_dict(), "room")
    empty = run_plots.plot_trajectories(str(tmp_path / "empty.png"), grid, cell_centre,
                                        {"robots": {}, "boxes": {}}, "room")
    image, blank = read_png(drawn.path), read_png(empty.path)
    assert image.shape[0] > 200 and image.shape[1] > 400
    # where the paths are (the robot's at x = 0.75 m, the stone's at 1.25 m), the picture is
    # not the floor's white; in the picture without paths it is
    for x in (0.75, 1.25):
        row, col = drawn.pixel(x, -0.5)
        assert off_white(image[row, col]), (x, image[row, col])
        row, col = empty.pixel(x, -0.5)
        assert not off_white(blank[row, col])
    path = str(tmp_path / "timeline.png")
    run_plots.plot_timeline(path, run_plots.timeline(EVENTS), "room")
    changed, shape = pixels_off_background(path)
    assert shape[1] == 1200 and changed > 0.05 * shape[0] * shape[1]
