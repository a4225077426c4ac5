"""The catkin conventions a ROS user relies on: rosrun finds every node once; the package
cloned into another workspace's src/ builds with catkin_make, and its install space
(catkin_make install) runs robot.launch against the simulator."""
import os
import shutil
import subprocess

import pytest
from std_msgs.msg import String
from nav_msgs.msg import Odometry

from pelea.transport import free_port
from support import ROOT, node_pid, wait_until

NODES = sorted(os.listdir(os.path.join(ROOT, "nodes")))
# what a fresh Debian shell has: no workspace sourced, Debian's python3 first
PLAIN_PATH = "/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin"
WORKSPACE_VARIABLES = ("ROS_PACKAGE_PATH", "CMAKE_PREFIX_PATH", "PYTHONPATH", "LD_LIBRARY_PATH",
                       "PKG_CONFIG_PATH", "ROSLISP_PACKAGE_DIRECTORIES", "P3DX_SOKOBAN_ROOT")


def plain_environment():
    env = {k: v for k, v in os.environ.items() if k not in WORKSPACE_VARIABLES}
    env["PATH"] = PLAIN_PATH
    return env


def sourced(setup_bash, base):
    """The environment after 'source setup_bash' in a shell with environment base."""
    out = subprocess.run(["bash", "-c", "source %s && env -0" % setup_bash], env=base,
                         stdout=subprocess.PIPE, check=True).stdout
    return dict(item.split("=", 1) for item in out.decode().split("\0") if "=" in item)


def rosrun_path(node, env):
    """What 'rosrun p3dx_sokoban NODE' would run (--prefix echo prints instead of running)."""
    run = subprocess.run(["rosrun", "--prefix", "echo", "p3dx_sokoban", node], env=env,
                         stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                         stderr=subprocess.STDOUT, text=True, timeout=60)
    assert run.returncode == 0, run.stdout
    assert "non-unique" not in run.stdout and "loop" not in run.stdout, run.stdout
    lines = run.stdout.split()
    assert len(lines) == 1, run.stdout
    return lines[0]


@pytest.mark.parametrize("node", NODES)
def test_rosrun_finds_each_node_once_in_the_set_up_workspace(node):
    path = rosrun_path(node, dict(os.environ))
    assert os.path.basename(path) == node and os.access(path, os.X_OK)


@pytest.fixture(scope="module")
def workspace(tmp_path_factory):
    """The repository's files copied into a new workspace's src/ (as a clone would be),
    built with catkin_make install."""
    ws = tmp_path_factory.mktemp("catkin_ws")
    package = ws / "src" / "p3dx_sokoban"
    files = subprocess.run(["git", "ls-files", "-co", "--exclude-standard"], cwd=ROOT,
                           stdout=subprocess.PIPE, text=True, check=True).stdout.split("\n")
    for name in filter(None, files):
        if os.path.exists(os.path.join(ROOT, name)):
            os.makedirs(os.path.dirname(package / name), exist_ok=True)
            shutil.copy2(os.path.join(ROOT, name), package / name)
    build = subprocess.run(["catkin_make", "-C", str(ws), "install",
                            "-DPYTHON_EXECUTABLE=/usr/bin/python3"],
                           cwd=ws, env=plain_environment(), stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT, text=True, timeout=600)
    assert build.returncode == 0, build.stdout[-4000:]
    return ws


def test_the_devel_space_of_a_cloned_workspace_is_the_package_users_get(workspace):
    env = sourced(workspace / "devel" / "setup.bash", plain_environment())
    found = subprocess.run(["rospack", "find", "p3dx_sokoban"], env=env, stdout=subprocess.PIPE,
                           text=True, check=True).stdout.strip()
    assert found == str(workspace / "src" / "p3dx_sokoban")
    for node in NODES:
        assert rosrun_path(node, env).startswith(str(workspace))


def test_the_install_space_runs_robot_launch(workspace, ros_node, rosmaster, tmp_path):
    env = sourced(workspace / "install" / "setup.bash", plain_environment())
    env.update(ROS_MASTER_URI=rosmaster, ROS_IP="127.0.0.1")
    share = subprocess.run(["rospack", "find", "p3dx_sokoban"], env=env, stdout=subprocess.PIPE,
                           text=True, check=True).stdout.strip()
    assert share == str(workspace / "install" / "share" / "p3dx_sokoban")
    bridge_port = free_port()
    states, poses = [], []
    subs = [ros_node.Subscriber("/player_01/bridge_state", String,
                                lambda m: states.append(m.data)),
            ros_node.Subscriber("/player_01/pose", Odometry, poses.append)]
    launches = []
    try:
        for args in (["simulator.launch", "problem:=%s/domains/experiment-2.pddl" % share,
                      "pty_dir:=%s" % tmp_path],
                     ["robot.launch", "robot:=player_01", "port:=%s/player_01" % tmp_path,
                      "bridge_port:=%d" % bridge_port, "bind_address:=127.0.0.1"]):
            log = open(tmp_path / (args[0] + ".log"), "w")
            launches.append((subprocess.Popen(["roslaunch", "p3dx_sokoban"] + args, env=env,
                                              stdin=subprocess.DEVNULL, stdout=log,
                                              stderr=subprocess.STDOUT,
                                              start_new_session=True), log))
        logs = lambda: "\n".join(open(log.name).read()[-2000:] for _, log in launches)
        wait_until(lambda: any("listening" in s for s in states) and len(poses) >= 5, 60,
                   lambda: "the installed robot stack's bridge and poses:\n" + logs())
        # the nodes run from the install space, not from this repository's workspace
        for node in ("/player_01/p2os_driver", "/player_01/controller", "/p3dx_sim"):
            with open("/proc/%d/cmdline" % node_pid(node), "rb") as f:
                command = f.read().replace(b"\0", b" ").decode()
            assert str(workspace / "install") in command, command
    finally:
        for sub in subs:
            sub.unregister()
        for proc, log in launches:
            if proc.poll() is None:
                os.killpg(proc.pid, 2)
                proc.wait(30)
            log.close()
