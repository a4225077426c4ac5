"""Fast Downward through its own command line (fast-downward.py), as planners.md advises:
the unified-planning API would add about 1.5 s per call.

The driver ships in the PyPI package up-fast-downward; P3DX_FAST_DOWNWARD may name another
fast-downward.py.
"""
import importlib.util
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from typing import List, Optional

from ..pddl.plan import Step, parse_plan

LAMA_FIRST = ["--alias", "lama-first"]

# Exit codes of the FD driver (driver/returncodes.py).
_UNSOLVABLE = {10, 11}            # proved unsolvable by the translator or the search
_INCOMPLETE = {12}                # search space exhausted without proof (incomplete search)
_OUT_OF_RESOURCES = {20, 21, 22, 23, 24}
_PLAN_FOUND = {0, 1, 2, 3}


class PlannerError(Exception):
    """The planner could not be run, or failed on its input."""


@dataclass
class PlannerResult:
    status: str                  # "solved", "unsolvable", "timeout", "unsolved"
    steps: Optional[List[Step]]
    seconds: float
    output: str

    @property
    def solved(self):
        return self.status == "solved"


def driver_path():
    """The fast-downward.py to run."""
    path = os.environ.get("P3DX_FAST_DOWNWARD")
    if path:
        if not os.path.isfile(path):
            raise PlannerError("P3DX_FAST_DOWNWARD=%s is not a file" % path)
        return path
    spec = importlib.util.find_spec("up_fast_downward")
    if spec is None or not spec.submodule_search_locations:
        raise PlannerError("Fast Downward is not installed: run tools/setup.sh, or "
                           "'pip install up-fast-downward', or set P3DX_FAST_DOWNWARD")
    return os.path.join(list(spec.submodule_search_locations)[0], "downward", "fast-downward.py")


def solve(domain_file, problem_file, search=LAMA_FIRST, time_limit=60.0, python=None):
    """Run FD on two PDDL files; returns a PlannerResult (raises PlannerError on bad input)."""
    with tempfile.TemporaryDirectory(prefix="p3dx-fd-") as work:
        plan_file = os.path.join(work, "plan")
        command = [python or sys.executable, driver_path(), "--plan-file", plan_file]
        if search and search[0] == "--alias":
            command += search[:2] + [os.path.abspath(domain_file), os.path.abspath(problem_file)]
            command += search[2:]
        else:
            command += [os.path.abspath(domain_file), os.path.abspath(problem_file)] + list(search)
        start = time.monotonic()
        try:
            run = subprocess.run(command, cwd=work, stdout=subprocess.PIPE,
                                 stderr=subprocess.STDOUT, text=True, timeout=time_limit)
        except subprocess.TimeoutExpired as e:
            out = e.stdout.decode(errors="replace") if isinstance(e.stdout, bytes) else e.stdout
            return PlannerResult("timeout", None, time.monotonic() - start, out or "")
        seconds = time.monotonic() - start
        code = run.returncode
        if code in _PLAN_FOUND and os.path.exists(plan_file):
            with open(plan_file) as f:
                return PlannerResult("solved", parse_plan(f.read(), plan_file), seconds,
                                     run.stdout)
        if code in _UNSOLVABLE:
            return PlannerResult("unsolvable", None, seconds, run.stdout)
        if code in _OUT_OF_RESOURCES:
            return PlannerResult("timeout", None, seconds, run.stdout)
        if code in _INCOMPLETE:
            return PlannerResult("unsolved", None, seconds, run.stdout)
        tail = "\n".join(run.stdout.strip().splitlines()[-8:])
        raise PlannerError("Fast Downward failed (exit %d):\n%s" % (code, tail))
