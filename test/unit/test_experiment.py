"""p3dx-experiment's pure parts: the launch file it writes, reading roslaunch's output for a
node that died, and the log lines it shows of that node."""
import math
import re
import xml.etree.ElementTree as ET

import pytest

from p3dx_sokoban import experiment


def test_every_node_that_reads_the_problem_gets_the_domain():
    text = experiment.launch_file("/maps/room.pddl", "/d/sokoban-twoplayer.pddl", ["player-01"],
                                  {"player-01": 9001}, "/tmp/pty")
    launch = ET.fromstring(text)
    sim = launch.find("node[@name='p3dx_sim']")
    assert sim.find("param[@name='domain']").get("value") == "/d/sokoban-twoplayer.pddl"
    rviz = launch.find("include[@file='$(find p3dx_sokoban)/launch/rviz.launch']")
    assert rviz.find("arg[@name='domain']").get("value") == "/d/sokoban-twoplayer.pddl"
    # every node of the run is required, logs to its own file and starts with only the
    # parameters given here
    assert sim.get("required") == "true" and sim.get("output") == "log"
    assert sim.get("clear_params") == "true"
    for include in launch.findall("include"):
        for arg, value in (("required", "true"), ("output", "log"), ("clear_params", "true")):
            assert include.find("arg[@name='%s']" % arg).get("value") == value


def test_accelerations_given_go_to_every_robot_stack_and_none_given_leave_the_robots_own():
    def stack_args(**limits):
        text = experiment.launch_file("/maps/room.pddl", "/d/sokoban-twoplayer.pddl",
                                      ["player-01", "player-02"],
                                      {"player-01": 9001, "player-02": 9002}, "/tmp/pty",
                                      **limits)
        stacks = [i for i in ET.fromstring(text).findall("include")
                  if i.get("file").endswith("robot.launch")]
        return [{a.get("name"): a.get("value") for a in s.findall("arg")} for s in stacks]

    for args in stack_args(accel=1.0, rot_accel=math.radians(300)):
        assert float(args["max_xaccel"]) == float(args["max_xdecel"]) == 1.0
        assert float(args["max_yawaccel"]) == float(args["max_yawdecel"]) == math.radians(300)
    (one, _) = stack_args(accel=0.6)
    assert float(one["max_xdecel"]) == 0.6 and "max_yawaccel" not in one
    for args in stack_args():
        assert not any(name.startswith("max_") for name in args)


def test_with_respawn_the_stacks_respawn_and_their_drivers_stay_required():
    text = experiment.launch_file("/maps/room.pddl", "/d/sokoban-twoplayer.pddl", ["player-01"],
                                  {"player-01": 9001}, "/tmp/pty", respawn=True)
    launch = ET.fromstring(text)
    (stack,) = [i for i in launch.findall("include") if i.get("file").endswith("robot.launch")]
    args = {a.get("name"): a.get("value") for a in stack.findall("arg")}
    assert (args["required"], args["respawn"]) == ("false", "true")
    assert "driver_required" not in args            # the driver respawns with the others
    assert launch.find("node[@name='p3dx_sim']").get("required") == "true"
    for name in ("player_01/motion-4", "player_01/controller-6", "player_02/localizer-12",
                 "player_01/p2os_driver-3"):
        assert experiment.RESPAWNING.match(name)
    assert not experiment.RESPAWNING.match("p3dx_sim-1")


@pytest.mark.parametrize("line, died", [
    ("[player_01/controller-6] process has died [pid 21703, exit code -9, cmd /x "
     "__name:=controller].", ("player_01/controller-6", -9)),
    ("\x1b[31m=====REQUIRED process [p3dx_sim-2] has died!", ("p3dx_sim-2", None)),
    ("process has died [pid 5, exit code 1, cmd /x].", (None, 1)),   # named on the line before
    ("\x1b[31m[player_01/controller-6] process has died [pid 32720, exit code -9, cmd /x",
     ("player_01/controller-6", -9)),                                # coloured red
    ("[INFO] bridge player_01: listening on 127.0.0.1:9001", None),
])
def test_roslaunch_lines_that_say_a_node_died(line, died):
    assert experiment.died_process(line) == died


def test_the_log_tail_is_the_nodes_output_file_else_its_rospy_log(tmp_path):
    run = tmp_path / "run-id"
    run.mkdir()
    (run / "player_01-controller-6-stdout.log").write_text(
        "".join("line %d\n" % i for i in range(30)) + "Traceback: boom\n")
    (run / "player_01-controller-6.log").write_text("rospy says\n")
    (run / "player_01-controller-16-stdout.log").write_text("another node\n")
    (run / "p3dx_sim-2.log").write_text("simulator's rospy log\n")
    [(name, lines)] = experiment.node_log_tail(str(tmp_path), "player_01/controller-6")
    assert name == "player_01-controller-6-stdout.log"
    assert lines[-1] == "Traceback: boom" and len(lines) == 15
    assert experiment.node_log_tail(str(tmp_path), "p3dx_sim-2") == [
        ("p3dx_sim-2.log", ["simulator's rospy log"])]
    assert experiment.node_log_tail(str(tmp_path), "rviz-9") == []


def test_help_describes_the_command_in_whole_sentences(capsys):
    with pytest.raises(SystemExit):
        experiment.main(["--help"])
    text = re.sub(r"\s+", " ", capsys.readouterr().out)
    assert ("One command per experiment: the simulator from a problem, one robot stack per "
            "player, the PELEA nodes, the bridges connected, no interaction (RF-002);") in text
    assert text.count("exit 0 when the goals hold") == 1


def test_an_unknown_simulator_profile_is_refused_before_anything_starts(capsys):
    with pytest.raises(SystemExit) as stop:
        experiment.main(["--sim-profile", "mobilesim"])
    assert stop.value.code == 2
    assert "unknown simulator profile 'mobilesim': choose from harsh, ideal, maker-p3dx, maker-sim, p3dx, slow-brake" \
        in capsys.readouterr().err


def test_a_malformed_or_missing_problem_is_one_line_naming_file_and_place(tmp_path, capsys):
    bad = tmp_path / "room.pddl"
    bad.write_text("(define (problem room) (:domain sokoban-twoplayer) (:objects")
    with pytest.raises(SystemExit) as stop:
        experiment.main([str(bad), "--domain", experiment.ROOT + "/domains/sokoban-twoplayer.pddl"])
    assert stop.value.code == 2
    err = capsys.readouterr().err
    assert "%s:1:" % bad in err and "expected ')'" in err and "Traceback" not in err
    with pytest.raises(SystemExit):
        experiment.main([str(tmp_path / "missing.pddl")])
    assert "missing.pddl" in capsys.readouterr().err


def test_localisation_errors_against_the_truth_interpolated_at_each_estimate():
    errors = experiment.PoseErrors()
    errors.add_truth("player-01", 10.0, 0.0, 0.0, 0.0)
    errors.add_truth("player-01", 10.1, 0.03, 0.0, 0.02)       # moving along +x
    errors.add_estimate("player-01", 10.05, 0.025, 0.0, 0.01)  # truth then: 0.015, yaw 0.01
    errors.add_estimate("player-01", 11.0, 9.0, 9.0, 0.0)      # no truth around it: ignored
    [(d, a)] = errors.errors("player-01")
    assert d == pytest.approx(0.01) and a == pytest.approx(0.0, abs=1e-12)
    summary = errors.summary()["player-01"]
    assert summary["samples"] == 1 and summary["max_m"] == pytest.approx(0.01)
    assert errors.summary().keys() == {"player-01"}


def test_stack_gaps_say_how_a_robot_moved_while_a_node_of_its_stack_was_dead():
    # player-01 drives at 0.3 m/s and stops 2 s after its driver died at t = 10, and the
    # driver is started again at t = 11.5; player-02 stands still when its Motion dies at
    # t = 20, then drives off at t = 21 although Motion never came back; player-03 turns
    # at 0.5 rad/s on the spot for 1 s after its Controller died at t = 30; player-04 drives
    # until t = 41.2 after its localizer died at t = 40, the localizer is started again at
    # t = 41, and from t = 41.4 the robot goes on (onto the grid): it stood still at 41.2
    truth = {"player-01": [(10 + 0.1 * i, 0.03 * min(i, 20), 0.0, 0.0) for i in range(40)],
             "player-02": [(20 + 0.1 * i, 0.03 * max(0, i - 10), 1.0, 0.0) for i in range(20)],
             "player-03": [(30 + 0.1 * i, 2.0, 2.0, 0.05 * min(i, 10)) for i in range(20)],
             "player-04": [(40 + 0.1 * i, 0.03 * (min(i, 12) + max(0, i - 14)), 3.0, 0.0)
                           for i in range(30)]}
    respawned = [("player_01/p2os_driver-8", -9, 10.0), ("player_02/motion-4", -9, 20.0),
                 ("player_03/controller-9", -9, 30.0), ("player_04/localizer-7", -9, 40.0)]
    restarted = [("player_01/p2os_driver-8", 11.5), ("player_01/p2os_driver-8", 5.0),
                 ("player_04/localizer-7", 41.0)]
    first, second, third, fourth = experiment.stack_gaps(respawned, restarted, truth)
    assert (first["robot"], first["restarted"]) == ("player-01", 11.5)
    assert first["robot_stopped_s"] == pytest.approx(2.0)
    assert first["robot_moved_m"] == pytest.approx(0.6)
    assert first["moved_while_down_m"] == 0.0
    assert second["restarted"] is None and second["robot_stopped_s"] == 0.0
    assert second["robot_moved_m"] == 0.0
    assert second["moved_while_down_m"] == pytest.approx(0.27)
    assert third["robot_stopped_s"] == pytest.approx(1.0) and third["robot_moved_m"] == 0.0
    assert third["robot_turned_deg"] == pytest.approx(math.degrees(0.5), abs=0.1)
    assert fourth["robot_stopped_s"] == pytest.approx(1.2)
    assert fourth["robot_moved_m"] == pytest.approx(0.36)
    assert fourth["moved_while_down_m"] == 0.0


def test_follow_yields_a_growing_log_line_by_line_until_its_writer_ends(tmp_path):
    import threading
    path = tmp_path / "pelea.log"
    path.write_text("old line\n")
    writing = threading.Event()
    writing.set()

    def writer():
        with open(path, "a") as f:
            for i in range(3):
                f.write("line %d\n" % i)
                f.flush()
            f.write("half a li")
            f.flush()
            f.write("ne\nno newline at the end")
        writing.clear()

    thread = threading.Thread(target=writer)
    thread.start()
    lines = list(experiment.follow(str(path), writing.is_set, offset=len("old line\n"),
                                   poll=0.01))
    thread.join()
    assert lines == ["line 0\n", "line 1\n", "line 2\n", "half a line\n",
                     "no newline at the end"]


def test_an_adopted_process_is_running_until_it_ends_even_as_a_zombie():
    import subprocess
    import sys
    child = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(30)"])
    adopted = experiment.AdoptedProcess(child.pid)
    assert adopted.poll() is None
    child.kill()
    # not waited for: the child is a zombie until child.wait(), and counts as ended
    adopted.wait(5)
    assert adopted.poll() == -1
    child.wait()
    assert experiment.AdoptedProcess(None).poll() == -1      # no process at all


def test_resume_says_why_a_folder_cannot_be_continued(tmp_path, capsys):
    import json
    with pytest.raises(SystemExit) as stop:
        experiment.main(["--resume", str(tmp_path)])
    assert stop.value.code == 2
    assert "no run record there" in capsys.readouterr().err
    # a run whose ROS side is gone: its world is gone with it
    (tmp_path / "run.json").write_text(json.dumps(
        {"args": {}, "master": "http://127.0.0.1:9", "roslaunch": 2 ** 22 + 1}))
    with pytest.raises(SystemExit) as stop:
        experiment.main(["--resume", str(tmp_path)])
    assert stop.value.code == 2
    assert "is gone, and the simulated world with it" in capsys.readouterr().err


def test_each_localizer_gets_its_robots_calibration_file(tmp_path, capsys):
    text = experiment.launch_file("/maps/room.pddl", "/d/sokoban-twoplayer.pddl",
                                  ["player-01", "player-02"], {"player-01": 9001,
                                                               "player-02": 9002},
                                  "/tmp/pty", calibration_dir="/cal", save_calibration=True)
    stacks = ET.fromstring(text).findall(
        "include[@file='$(find p3dx_sokoban)/launch/robot.launch']")
    assert len(stacks) == 2
    for include in stacks:
        robot = include.find("arg[@name='robot']").get("value").replace("_", "-")
        assert include.find("arg[@name='calibration_file']").get("value") == \
            "/cal/%s.yaml" % robot
        assert include.find("arg[@name='save_calibration']").get("value") == "true"
    # the options are checked before anything starts
    for argv, said in ((["--save-calibration"], "--save-calibration needs --calibration DIR"),
                       (["--calibration", str(tmp_path / "none")], "no such folder"),
                       (["--calibration", str(tmp_path), "--no-localize"],
                        "--no-localize leaves them out")):
        with pytest.raises(SystemExit) as stop:
            experiment.main(argv)
        assert stop.value.code == 2 and said in capsys.readouterr().err
