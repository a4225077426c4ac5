#!/bin/bash
# One-command set-up for p3dx_sokoban on Debian 12 (run as root, or with sudo for the apt step).
# Idempotent: installs only what is missing, then (re)builds the catkin workspace.
#
#   tools/setup.sh            # apt packages + venv + planner + catkin build
#   source env.bash             # afterwards: ROS environment, venv, planner path
#
# What it leaves:
#   .venv/          Python venv over Debian's /usr/bin/python3 (--system-site-packages, so rospy is seen)
#                   holding the PyPI-only dependencies (the Fast Downward planner)
#   .catkin_ws/     catkin workspace; its src/p3dx_sokoban/ is a folder of links to this
#                   repository's entries (not one link to the repository itself, which holds
#                   .catkin_ws: rospack and rosrun would crawl the package inside itself)
set -eo pipefail

REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="$REPO/.venv"
WS="$REPO/.catkin_ws"

# Debian's ROS 1 packages (README.md, "Dependencies", says what each is for).
APT_PACKAGES=(
  g++ make                          # catkin's CMake project needs a C/C++ compiler and make
  catkin rosbash ros-message-generation ros-message-runtime rosout
  python3-rospy python3-roslaunch python3-rostopic python3-rosnode python3-rosmsg
  python3-rostest librostest-dev python3-rosgraph
  ros-std-msgs ros-geometry-msgs ros-nav-msgs ros-sensor-msgs
  libstd-msgs-dev libgeometry-msgs-dev libnav-msgs-dev libsensor-msgs-dev
  python3-std-msgs python3-geometry-msgs python3-nav-msgs python3-sensor-msgs python3-tf2-ros
  python3-pytest python3-venv python3-serial python3-lxml python3-zmq
  python3-rosbag python3-roslib python3-matplotlib  # run records: bags, plots
  python3-rospkg python3-yaml        # the rviz view fitted to a problem
  python3-visualization-msgs ros-visualization-msgs libvisualization-msgs-dev
  rviz xvfb
  iproute2 procps
)
# PyPI packages that Debian does not have; they go into the venv (module to check = package).
PIP_PACKAGES=("up_fast_downward=up-fast-downward==1.0.0" "up_symk=up-symk==1.6.0")

log() { echo "[setup] $*"; }

missing_apt_packages() {
  local pkg status
  for pkg in "${APT_PACKAGES[@]}"; do
    status="$(dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null || true)"
    [[ "$status" == "install ok installed" ]] || echo "$pkg"
  done
}

install_apt() {
  local missing
  missing="$(missing_apt_packages)"
  if [[ -z "$missing" ]]; then
    log "apt packages: all present"
    return
  fi
  log "apt packages missing: $(echo $missing)"
  local sudo=""
  [[ "$(id -u)" == 0 ]] || sudo="sudo"
  # --error-on=any: a source that cannot be reached is an error, not a warning that leaves
  # an old or empty package list behind
  if ! $sudo apt-get update -q --error-on=any -o Acquire::Retries=2 -o Acquire::http::Timeout=30; then
    echo "[setup] apt-get update could not read every package source (above): check the" \
         "network or /etc/apt/sources.list*, then run tools/setup.sh again" >&2
    exit 1
  fi
  # shellcheck disable=SC2086
  if ! DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends $missing; then
    echo "[setup] apt-get install failed (above); nothing else was changed" >&2
    exit 1
  fi
}

# roslaunch resolves the machine name 'localhost'; a debootstrap root or a bare container
# has no /etc/hosts at all.
ensure_localhost() {
  getent hosts localhost >/dev/null && return
  local sudo=""
  [[ "$(id -u)" == 0 ]] || sudo="sudo"
  log "'localhost' does not resolve: adding it to /etc/hosts"
  printf '127.0.0.1\tlocalhost\n::1\tlocalhost ip6-localhost ip6-loopback\n' | $sudo tee -a /etc/hosts >/dev/null
}

install_venv() {
  if [[ ! -x "$VENV/bin/python" ]]; then
    log "creating venv $VENV over /usr/bin/python3"
    /usr/bin/python3 -m venv --system-site-packages "$VENV"
  fi
  local entry module missing=()
  for entry in "${PIP_PACKAGES[@]}"; do
    module="${entry%%=*}"
    # find_spec, not import: up_fast_downward's __init__ wants unified_planning, which we
    # do not install (we run the planners' own command lines)
    "$VENV/bin/python" -c "import importlib.util as u, sys; sys.exit(u.find_spec('$module') is None)" \
      || missing+=("${entry#*=}")
  done
  if [[ ${#missing[@]} -eq 0 ]]; then
    log "pip packages: all present"
  else
    log "installing ${missing[*]} into the venv"
    "$VENV/bin/python" -m pip install -q --disable-pip-version-check "${missing[@]}"
  fi
}

# The workspace's package folder: one link per top-level entry of the repository, hidden
# ones (.catkin_ws, .venv, .git) left out, so that the package does not contain its workspace.
link_package() {
  local pkg="$WS/src/p3dx_sokoban" entry name
  if [[ -L "$pkg" ]]; then
    # an older set-up linked the whole repository: start the workspace afresh
    log "replacing the workspace's link to the repository by a folder of links"
    rm -rf "$pkg" "$WS/build" "$WS/devel"
  fi
  mkdir -p "$pkg"
  for entry in "$pkg"/*; do                      # links whose target is gone
    [[ -L "$entry" && ! -e "$entry" ]] && rm -f "$entry"
  done
  for entry in "$REPO"/*; do
    name="$(basename "$entry")"
    [[ "$name" == test-results ]] && continue
    [[ -L "$pkg/$name" ]] || ln -s "$entry" "$pkg/$name"
  done
}

build_workspace() {
  mkdir -p "$WS/src"
  link_package
  log "building catkin workspace $WS"
  # The venv's python is Debian's python3 plus the venv's packages; catkin must not pick pyenv's.
  (cd "$WS" && catkin_make -DPYTHON_EXECUTABLE="$VENV/bin/python" >"$WS/build.log" 2>&1) || {
    tail -n 40 "$WS/build.log"
    echo "[setup] catkin_make failed; full log in $WS/build.log" >&2
    exit 1
  }
}

main() {
  install_apt
  ensure_localhost
  install_venv
  build_workspace
  log "done: run 'source $REPO/env.bash' to use the package"
}

# sourced (by a test, for one step), it only defines the steps
[[ "${BASH_SOURCE[0]}" != "$0" ]] || main "$@"
