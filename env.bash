# Source this file (bash) after tools/setup.sh:   source env.bash
# It sets up the catkin workspace's ROS environment and puts the venv (planner) first on PATH.
_p3dx_root="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
if [ ! -f "$_p3dx_root/.catkin_ws/devel/setup.bash" ]; then
  echo "p3dx_sokoban is not built yet: run $_p3dx_root/tools/setup.sh first" >&2
  return 1 2>/dev/null || exit 1
fi
source "$_p3dx_root/.catkin_ws/devel/setup.bash"
export PATH="$_p3dx_root/.venv/bin:$PATH"
export P3DX_SOKOBAN_ROOT="$_p3dx_root"
unset _p3dx_root
