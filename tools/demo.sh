#!/bin/bash
# The main job (set-up first, so that a fresh clone on a fresh Debian 12 just works):
# the thesis's experiment 3 on the built-in simulator, end to end - two P3-DX robots, one
# freeing the other, both pushing the big box, every box onto its goal - judged by the
# simulator's ground truth (exit 0 = solved).
#   tools/demo.sh [PROBLEM.pddl] [--rviz] [--planner symk]
set -eo pipefail
REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$REPO/tools/setup.sh"
source "$REPO/env.bash"
if [[ $# -gt 0 && "$1" != -* ]]; then
  problem="$1"; shift
else
  problem="$REPO/domains/experiment-3.pddl"
fi
exec p3dx-experiment "$problem" "$@"
