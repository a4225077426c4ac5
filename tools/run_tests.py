#!/usr/bin/env python3
"""Run every test of the package and print one summary: pytest (pure modules, planner, ROS
node-level tests with a private master), then each rostest file in test/rostest/.

The rostest files run ROSTEST_JOBS at a time (default 2): each is an experiment whose robots
move in real time, so the suite waits on them more than it computes (one two-robot
experiment keeps 0.7 of a core busy), and each rostest has its own master on a free port
and its own ROS_HOME. Each one's output is printed whole when it ends.

Called by tools/test.sh after set-up, inside the package's environment (env.bash).
The last line is 'N passed, N failed'; the exit status is non-zero when any test failed.
"""
import glob
import os
import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from concurrent.futures import ThreadPoolExecutor

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RESULTS = os.path.join(ROOT, "test-results")


def failure_line(problem):
    """The line of a failure's text that says what went wrong: the exception and its message
    (e.g. 'AssertionError: 0.021 not less than 0.02 : {...}'), else its message, else the
    text's last line."""
    lines = "\n".join(filter(None, (problem.get("message"), problem.text))).splitlines()
    said = [l.strip() for l in lines if re.match(r"\s*[\w.]*(Error|Exception|Failure)\b", l)]
    line = said[-1] if said else (problem.get("message") or (lines[-1] if lines else "")).strip()
    return line[:600]


def junit_counts(path):
    """(passed, failed, names of failed) of a JUnit XML file."""
    passed, failed, names = 0, 0, []
    for case in ET.parse(path).getroot().iter("testcase"):
        if case.find("skipped") is not None:
            failed += 1  # a skipped test asserts nothing: count it against us
            names.append(case.get("classname", "") + "." + case.get("name", "") + " (skipped)")
        elif case.find("failure") is not None or case.find("error") is not None:
            failed += 1
            problem = case.find("failure") if case.find("failure") is not None else case.find("error")
            names.append(case.get("classname", "") + "." + case.get("name", "")
                         + (": " + failure_line(problem)))
        else:
            passed += 1
    return passed, failed, names


def run_pytest(extra_args):
    xml = os.path.join(RESULTS, "pytest.xml")
    code = subprocess.call([sys.executable, "-m", "pytest", "--junitxml", xml] + extra_args,
                           cwd=ROOT)
    if not os.path.exists(xml):
        return 0, 1, ["pytest produced no results (exit %d)" % code], code
    passed, failed, names = junit_counts(xml)
    if code not in (0, 1) and failed == 0:  # usage error, interrupted, collection error
        failed, names = failed + 1, names + ["pytest exit status %d" % code]
    return passed, failed, names, code


def run_rostest(test_file):
    name = os.path.splitext(os.path.basename(test_file))[0]
    ros_home = os.path.join(RESULTS, "rostest-" + name)
    env = dict(os.environ, ROS_HOME=ros_home)
    # Not --text: with it rostest writes no result files and always exits 0.
    run = subprocess.run(["rostest", "p3dx_sokoban", os.path.basename(test_file)],
                         env=env, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                         text=True, errors="replace")
    code = run.returncode
    print("\n=== rostest %s\n%s" % (os.path.relpath(test_file, ROOT), run.stdout), end="",
          flush=True)
    passed = failed = 0
    names = []
    for xml in glob.glob(os.path.join(ros_home, "test_results", "p3dx_sokoban", "rosunit-*.xml")):
        p, f, n = junit_counts(xml)
        passed, failed, names = passed + p, failed + f, names + n
    if failed == 0 and (code != 0 or passed == 0):
        # a test node that never reported counts as a failure
        failed, names = 1, ["%s: no passing results (rostest exit status %d)" % (name, code)]
    return passed, failed, names, code


def main():
    shutil.rmtree(RESULTS, ignore_errors=True)
    os.makedirs(RESULTS)
    passed, failed, names, _ = run_pytest(sys.argv[1:])
    jobs = int(os.environ.get("ROSTEST_JOBS", "2"))
    test_files = sorted(glob.glob(os.path.join(ROOT, "test", "rostest", "*.test")))
    with ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
        for p, f, n, _ in pool.map(run_rostest, test_files):
            passed, failed, names = passed + p, failed + f, names + n
    print("\n=== summary (pytest + rostest; results in %s)" % os.path.relpath(RESULTS, ROOT))
    for n in names:
        print("FAILED " + n)
    print("%d passed, %d failed" % (passed, failed))
    return 1 if failed or passed == 0 else 0


if __name__ == "__main__":
    sys.exit(main())
