"""A run you can look at afterwards (docs/experiments.md): experiment 2 with --record leaves a
bag of the listed topics over the run, p3dx-replay publishes it again, both pictures are
drawn, and p3dx-report makes one page of it."""
import json
import os
import signal
import subprocess
import time

import pytest

from p3dx_sokoban import recording
from pelea.transport import free_port
from support import DOMAINS


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    """One recorded run of experiment 2 (parallel) on a master of its own: its summary."""
    folder = tmp_path_factory.mktemp("recorded")
    summary = str(folder / "summary.json")
    env = dict(os.environ, ROS_MASTER_URI="http://127.0.0.1:%d" % free_port())
    run = subprocess.run(["p3dx-experiment", os.path.join(DOMAINS, "experiment-2.pddl"),
                          "--parallel", "--record", "--summary", summary], env=env,
                         stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stdout[-3000:]
    with open(summary) as f:
        result = json.load(f)
    result["stdout"] = run.stdout
    return result


def test_the_bag_holds_every_listed_topic_over_the_run(recorded):
    import rosbag
    bag_path = os.path.join(recorded["work"], recording.BAG)
    assert recorded["bag"] == bag_path and "bag: %s" % bag_path in recorded["stdout"]
    with rosbag.Bag(bag_path) as bag:
        info = bag.get_type_and_topic_info().topics
        duration = bag.get_end_time() - bag.get_start_time()
        poses = [t.to_sec() for _, _, t in bag.read_messages(topics=["/player_01/pose"])]
    # every topic, those published once or twice too (the latched map; experiment 2's two
    # joint pushes), but /tf_static: in a localised run every map -> ROBOT/odom is the
    # localizer's, on /tf, which a replay rebuilds
    expected = set(recording.topics(["player-01", "player-02"])) - {"/tf_static"}
    assert expected <= set(info), sorted(expected - set(info))
    assert "/tf" not in info
    assert info["/sim/joint_pushes"].message_count == 1      # the big box's two pushes, one run
    assert info["/player_01/sensors"].message_count > 100
    assert recorded["recorder_cpu_seconds"] > 0                 # the kernel's figure
    # the bag spans the run: the recorder starts with the master, before the robots' stacks
    # and PELEA, and stops after the mission has ended, so the bag, and the robot's pose in
    # it, last longer than the mission (the start-up before them is not the run's: it took
    # 15-25 s, longer in a fresh root)
    mission = recorded["mission_seconds"]
    assert duration > mission > 10, (duration, mission)
    assert max(poses) - min(poses) > mission, (max(poses) - min(poses), mission)


def test_the_run_is_slower_than_its_physical_limit(recorded):
    from pelea.monitoring import read_results
    record = read_results(recorded["results"][-1])
    mission, bound = recorded["mission_seconds"], recorded["bound_seconds"]
    assert (mission, bound) == (float(record["MISSIONTIME"]), float(record["MISSIONBOUND"]))
    # experiment 2: at least its joint push of the big box two cells on (one run), 1 m at
    # 0.3 m/s and 0.3 m/s^2: 4.33 s
    assert 4.3 < bound < mission, (bound, mission)
    assert "the schedule's physical limit %.1f s; ratio %.2f" % (
        bound, mission / bound) in recorded["stdout"]


def test_p3dx_replay_publishes_the_run_again(recorded, tmp_path):
    uri = "http://127.0.0.1:%d" % free_port()
    env = dict(os.environ, ROS_MASTER_URI=uri, ROS_HOME=str(tmp_path))
    log = open(tmp_path / "replay.log", "w")
    replay = subprocess.Popen(["p3dx-replay", recorded["work"], "--no-rviz", "--rate", "2"],
                              env=env, stdin=subprocess.DEVNULL, stdout=log,
                              stderr=subprocess.STDOUT, start_new_session=True)
    try:
        import rosgraph
        deadline = time.monotonic() + 60
        while not rosgraph.is_master_online(uri):
            assert time.monotonic() < deadline and replay.poll() is None, "no master"
            time.sleep(0.2)
        echo = subprocess.run(["rostopic", "echo", "-n", "3", "/player_01/pose/pose/pose/"
                               "position/x"], env=env, capture_output=True, text=True,
                              timeout=60)
        values = [float(v) for v in echo.stdout.split() if v != "---"]
        assert echo.returncode == 0 and len(values) == 3, echo.stdout + echo.stderr
        # tf, rebuilt from the odometry and the map poses (the bag has no /tf)
        tf = subprocess.run(["rostopic", "echo", "-n", "40", "/tf"], env=env,
                            capture_output=True, text=True, timeout=60)
        for child in ("player_01/odom", "player_01/base_link", "player_02/odom",
                      "player_02/base_link"):
            assert 'child_frame_id: "%s"' % child in tf.stdout, tf.stdout[-2000:]
        clock = subprocess.run(["rostopic", "echo", "-n", "1", "/clock"], env=env,
                               capture_output=True, text=True, timeout=30)
        assert "secs:" in clock.stdout                          # simulated time from the bag
        # the simulator's markers, drawn again from the replayed ground truth, labelled
        markers = subprocess.run(["rostopic", "echo", "-n", "1", "/sim/markers"], env=env,
                                 capture_output=True, text=True, timeout=30)
        for name in ("player-01", "player-02", "big-01"):
            assert 'text: "%s"' % name in markers.stdout, markers.stdout[-2000:]
        assert replay.wait(120) == 0                            # it ends when the bag does
    finally:
        if replay.poll() is None:
            os.killpg(replay.pid, signal.SIGINT)
            replay.wait(20)
        log.close()


def pixels_of(path, rgb):
    import matplotlib.image as mpimg
    image = mpimg.imread(path)[:, :, :3]
    return int((abs(image - rgb).sum(axis=2) < 0.08).sum()), image.shape


def test_both_pictures_show_the_run(recorded):
    import matplotlib.colors
    from p3dx_sokoban.run_plots import ROBOT_COLOURS, bar_rgb
    trajectories, timeline = (os.path.join(recorded["work"], n)
                              for n in ("trajectories.png", "timeline.png"))
    assert recorded["pictures"] == [trajectories, timeline]
    for colour in ROBOT_COLOURS[:2]:
        # far more than the legend's lines (about 55 pixels of the colour): each robot's
        # paths are drawn (true, odometry and estimate over each other: 390-500 pixels in
        # this run, as the lines happen to overlap)
        count, shape = pixels_of(trajectories, matplotlib.colors.to_rgb(colour))
        assert count > 300 and shape[0] > 300 and shape[1] > 500, (colour, count, shape)
        # a lane of action bars per robot
        count, shape = pixels_of(timeline, bar_rgb(colour))
        assert shape[1] == 1200 and count > 5000, (colour, count, shape)
    # the physical limit's line across the lanes
    count, _ = pixels_of(timeline, matplotlib.colors.to_rgb("green"))
    assert count > 100, count


def test_p3dx_report_makes_one_page(recorded, tmp_path):
    out = tmp_path / "report.html"
    run = subprocess.run(["p3dx-report", recorded["work"], "-o", str(out)], capture_output=True,
                         text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    page = out.read_text()
    assert "experiment-2" in page and "<td>yes</td>" in page
    for picture in ("trajectories.png", "timeline.png"):
        src = os.path.relpath(os.path.join(recorded["work"], picture), str(tmp_path))
        assert "src='%s'" % src in page and (tmp_path / src).exists()
    bad = subprocess.run(["p3dx-report", str(tmp_path), "-o", str(out)], capture_output=True,
                         text=True, timeout=60)
    assert bad.returncode == 2 and "no readable summary.json" in bad.stderr
