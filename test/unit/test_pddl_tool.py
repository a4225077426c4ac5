"""The pelea-pddl command line: what a user sees for good and for malformed files."""
import os

from support import DOMAINS, pelea_pddl


def test_check_accepts_every_shipped_file(ipc_dir):
    files = sorted(os.path.join(DOMAINS, f) for f in os.listdir(DOMAINS))
    files += sorted(os.path.join(ipc_dir, f) for f in os.listdir(ipc_dir) if f.endswith(".pddl"))
    run = pelea_pddl("check", *files)
    assert run.returncode == 0, run.stdout
    assert len(run.stdout.splitlines()) == len(files) == 27
    assert all(line.startswith("ok ") for line in run.stdout.splitlines())


def test_malformed_file_gets_one_line_with_its_line_number(tmp_path):
    good = open(os.path.join(DOMAINS, "experiment-2.pddl")).read().splitlines()
    target = next(i for i, line in enumerate(good) if "(at player-01" in line)
    good[target] = good[target].replace("(at player-01", "(at player-01 pos-99-1")
    bad = tmp_path / "experiment-2-bad.pddl"
    bad.write_text("\n".join(good) + "\n")
    (tmp_path / "sokoban-twoplayer.pddl").write_text(
        open(os.path.join(DOMAINS, "sokoban-twoplayer.pddl")).read())
    run = pelea_pddl("check", str(bad))
    assert run.returncode == 1
    (line,) = run.stdout.splitlines()
    assert line.startswith("error   %s:%d:" % (bad, target + 1))
    assert "takes 2 argument(s), found 3" in line


def test_missing_domain_is_explained(tmp_path):
    problem = tmp_path / "lonely.pddl"
    problem.write_text(open(os.path.join(DOMAINS, "experiment-1.pddl")).read())
    run = pelea_pddl("map", str(problem))
    assert run.returncode == 1
    assert "no domain file for domain 'sokoban-sequential'" in run.stderr


def test_map_prints_the_grid():
    run = pelea_pddl("map", os.path.join(DOMAINS, "experiment-1.pddl"))
    assert run.returncode == 0, run.stderr
    assert "#   @   #\n#   .   #\n# $ . $ #" in run.stdout


def test_from_map_writes_a_problem_that_checks(tmp_path):
    (tmp_path / "room.map").write_text("######\n#@$ .#\n######\n")
    run = pelea_pddl("from-map", str(tmp_path / "room.map"), "--name", "room",
                     "--domain", "sokoban-sequential")
    assert run.returncode == 0, run.stderr
    (tmp_path / "room.pddl").write_text(run.stdout)
    (tmp_path / "sokoban-sequential.pddl").write_text(
        open(os.path.join(DOMAINS, "sokoban-sequential.pddl")).read())
    check = pelea_pddl("check", str(tmp_path / "room.pddl"))
    assert check.returncode == 0 and check.stdout.startswith("ok "), check.stdout
