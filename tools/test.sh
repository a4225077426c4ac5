#!/bin/bash
# Run all tests (set-up first, so that a fresh clone on a fresh Debian 12 just works).
#   tools/test.sh                 # everything
#   tools/test.sh -k grid         # extra arguments go to pytest
set -eo pipefail
REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$REPO/tools/setup.sh"
source "$REPO/env.bash"
export ROS_IP=127.0.0.1           # keep node URIs on loopback
unset ROS_HOSTNAME
exec python "$REPO/tools/run_tests.py" "$@"
