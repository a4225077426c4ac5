#!/bin/bash
# The main job (set-up first, so that a fresh clone on a fresh Debian 12 just works).
# Until the robot stack lands (issues 3-6) the job that exists is the planning side alone:
# print experiment 3's map, plan it with Fast Downward, and check the plan on the PDDL model.
#   tools/demo.sh [PROBLEM.pddl]
set -eo pipefail
REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$REPO/tools/setup.sh"
source "$REPO/env.bash"
exec pelea-pddl plan "${1:-$REPO/domains/experiment-3.pddl}"
