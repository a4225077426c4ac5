"""Fast Downward and its fork SymK through their own command line (fast-downward.py), as
planners.md advises: the unified-planning API would add about 1.5 s per call.

The drivers ship in the PyPI packages up-fast-downward (LAMA) and up-symk (SymK, optimal);
P3DX_FAST_DOWNWARD / P3DX_SYMK may name other fast-downward.py files.
"""
import importlib.util
import math
import os
import resource
import signal
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import dataclass
from typing import List, Optional

from ..pddl.plan import Step, parse_plan

LAMA_FIRST = ["--alias", "lama-first"]
SYMK_BIDIRECTIONAL = ["--search", "sym_bd()"]
# (environment variable, PyPI package, folder of fast-downward.py inside it)
FAST_DOWNWARD = ("P3DX_FAST_DOWNWARD", "up_fast_downward", "downward")
SYMK = ("P3DX_SYMK", "up_symk", "symk")

# Exit codes of the FD driver (driver/returncodes.py).
_UNSOLVABLE = {10, 11}            # proved unsolvable by the translator or the search
_INCOMPLETE = {12}                # search space exhausted without proof (incomplete search)
_OUT_OF_RESOURCES = {20, 21, 22, 23, 24}
_PLAN_FOUND = {0, 1, 2, 3}


class PlannerError(Exception):
    """The planner could not be run, or failed on its input."""


@dataclass
class PlannerResult:
    status: str                  # "solved", "unsolvable", "timeout", "unsolved", "cancelled"
    steps: Optional[List[Step]]
    seconds: float
    output: str
    planner: Optional[str] = None   # which planner answered (a portfolio's member)

    @property
    def solved(self):
        return self.status == "solved"


def driver_path(planner=FAST_DOWNWARD):
    """The fast-downward.py to run."""
    variable, package, folder = planner
    path = os.environ.get(variable)
    if path:
        if not os.path.isfile(path):
            raise PlannerError("%s=%s is not a file" % (variable, path))
        return path
    spec = importlib.util.find_spec(package)
    if spec is None or not spec.submodule_search_locations:
        raise PlannerError("%s is not installed: run tools/setup.sh, or 'pip install %s', or "
                           "set %s" % (package, package.replace("_", "-"), variable))
    return os.path.join(list(spec.submodule_search_locations)[0], folder, "fast-downward.py")


def run_group(command, cwd, time_limit, cancel=None, nice=0, cpu_limit=None):
    """Run a command in a process group of its own: (exit code or None, output). None when
    it ran out of time_limit or cancel (a threading.Event) was set: then the whole group
    (FD's driver and its translate and search children) is killed. nice: the niceness added
    (a portfolio's second planner yields the CPU to the first); cpu_limit: s of CPU after
    which the process is killed even when its caller is gone (RLIMIT_CPU)."""
    if nice:
        command = ["nice", "-n", str(nice)] + list(command)
    limit = None
    if cpu_limit:
        limit = lambda: resource.setrlimit(resource.RLIMIT_CPU, (cpu_limit, cpu_limit + 1))
    proc = subprocess.Popen(command, cwd=cwd, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, start_new_session=True,
                            preexec_fn=limit)
    done, stopped = threading.Event(), []

    def watch():
        deadline = time.monotonic() + time_limit
        while not done.is_set():
            if time.monotonic() > deadline or (cancel is not None and cancel.is_set()):
                stopped.append(1)
                try:
                    os.killpg(proc.pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
                return
            done.wait(0.02)

    threading.Thread(target=watch, daemon=True).start()
    out, _ = proc.communicate()
    done.set()
    return (None if stopped else proc.returncode), out


def solve(domain_file, problem_file, search=LAMA_FIRST, time_limit=60.0, planner=FAST_DOWNWARD,
          cancel=None, nice=0, task=None):
    """Run FD (or SymK) on two PDDL files; returns a PlannerResult (raises PlannerError when
    the planner fails on its input). cancel: a threading.Event that stops the run; nice: see
    run_group; task: a SAS+ file that translate() made of these files, so that only the
    search runs."""
    inputs = [task] if task else [os.path.abspath(domain_file), os.path.abspath(problem_file)]
    with tempfile.TemporaryDirectory(prefix="p3dx-fd-") as work:
        plan_file = os.path.join(work, "plan")
        # the driver's own limit too (CPU time of each component): a planner whose caller
        # was killed (a Decision Support that died) does not run on for ever
        command = [sys.executable, driver_path(planner), "--plan-file", plan_file,
                   "--overall-time-limit", "%ds" % math.ceil(time_limit + 1)]
        if search and search[0] == "--alias":
            command += search[:2] + inputs + search[2:]
        else:
            command += inputs + list(search)
        start = time.monotonic()
        code, output = run_group(command, work, time_limit, cancel, nice)
        return _result(code, output, time.monotonic() - start, plan_file, cancel)


def translate(domain_file, problem_file, folder, time_limit=60.0, cancel=None):
    """Fast Downward's translator alone (its PyPI package fast-downward.translate, as the
    driver runs it, without the driver's own start-up), into folder: (None, the SAS+ file)
    for the searches (solve's task), or (a PlannerResult, None) when translating ended it
    (out of time or memory). Raises PlannerError on bad input."""
    sas_file = os.path.join(folder, "output.sas")
    command = [sys.executable, "-m", "fast_downward.translate", os.path.abspath(domain_file),
               os.path.abspath(problem_file), "--sas-file", sas_file]
    start = time.monotonic()
    code, output = run_group(command, folder, time_limit, cancel,
                             cpu_limit=math.ceil(time_limit + 1))
    if code == 0 and os.path.exists(sas_file):
        return None, sas_file
    return _result(code, output, time.monotonic() - start, None, cancel), None


def _result(code, output, seconds, plan_file, cancel):
    """The PlannerResult of a driver run that ended with exit code (None: stopped by
    run_group), or PlannerError."""
    if code is None:
        return PlannerResult("cancelled" if cancel is not None and cancel.is_set()
                             else "timeout", None, seconds, output or "")
    if plan_file and code in _PLAN_FOUND and not os.path.exists(plan_file) \
            and os.path.exists(plan_file + ".1"):
        plan_file += ".1"                       # anytime searches number their plans
    if plan_file and code in _PLAN_FOUND and os.path.exists(plan_file):
        with open(plan_file) as f:
            return PlannerResult("solved", parse_plan(f.read(), plan_file), seconds, output)
    if code in _UNSOLVABLE:
        return PlannerResult("unsolvable", None, seconds, output)
    if code in _OUT_OF_RESOURCES:
        return PlannerResult("timeout", None, seconds, output)
    if code in _INCOMPLETE:
        return PlannerResult("unsolved", None, seconds, output)
    tail = "\n".join(output.strip().splitlines()[-8:])
    raise PlannerError("Fast Downward failed (exit %d):\n%s" % (code, tail))
