"""The thesis's planner, Metric-FF, for users who have an `ff` binary on PATH (neither PyPI
nor Debian ships one for Linux: planners.md)."""
import os
import shutil
import subprocess
import time

from ..pddl.plan import parse_plan
from .fast_downward import PlannerError, PlannerResult


def solve(domain_file, problem_file, time_limit=60.0, binary=None):
    ff = binary or os.environ.get("P3DX_FF") or shutil.which("ff")
    if not ff:
        raise PlannerError("Metric-FF needs an 'ff' binary on PATH (or P3DX_FF)")
    start = time.monotonic()
    try:
        run = subprocess.run([ff, "-o", os.path.abspath(domain_file), "-f",
                              os.path.abspath(problem_file)], stdout=subprocess.PIPE,
                             stderr=subprocess.STDOUT, text=True, timeout=time_limit)
    except subprocess.TimeoutExpired as e:
        return PlannerResult("timeout", None, time.monotonic() - start, str(e.stdout or ""))
    seconds = time.monotonic() - start
    out = run.stdout
    if "found legal plan" in out:
        # FF's plan: 'step    0: MOVE ...' then '        1: ...', up to a blank line
        lines, on = [], False
        for line in out.splitlines():
            if "found legal plan" in line:
                on = True
            elif on and ":" in line and line.strip():
                lines.append(line.strip())
            elif on and lines and not line.strip():
                break
        return PlannerResult("solved", parse_plan("\n".join(lines), "ff output"), seconds, out)
    if "goal can be simplified to TRUE" in out:
        return PlannerResult("solved", [], seconds, out)
    if "unsolvable" in out or "simplified to FALSE" in out:
        return PlannerResult("unsolvable", None, seconds, out)
    raise PlannerError("Metric-FF failed (exit %d): %s" % (run.returncode,
                                                          out.strip().splitlines()[-1:] or ""))
