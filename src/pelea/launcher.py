"""pelea-launch -c configuration.xml: every node of a PELEA configuration, each its own
process, Monitoring first (RF-001); --only NAMES starts some (the Execution of a second PC).
Exits with Monitoring's status. python3 -m pelea.launcher runs it too."""
import argparse
import signal
import subprocess
import sys
import threading
import time

from .config import ConfigError, load
from .core import MODE_CLIENT, MODE_SERVER, NodeType


def _pump(proc, prefix):
    for line in proc.stdout:
        sys.stdout.write(line if line.startswith("[") else "[%s] %s" % (prefix, line))
        sys.stdout.flush()


def main(argv=None):
    parser = argparse.ArgumentParser(prog="pelea-launch",
                                     description="start every node of a PELEA configuration")
    parser.add_argument("-c", dest="config", required=True)
    parser.add_argument("--only", default="", help="comma-separated node names to start "
                        "(default: all; e.g. the Execution of a second PC)")
    args = parser.parse_args(argv)
    try:
        config = load(args.config)
    except ConfigError as e:
        print("pelea-launch: %s" % e, file=sys.stderr)
        return 2
    names = [n for n in config.nodes if not args.only or n in args.only.split(",")]
    order = sorted(names, key=lambda n: config.node_type(n) != NodeType.MONITORING)
    procs = {}
    for name in order:
        t = config.node_type(name)
        mode = MODE_SERVER if t == NodeType.MONITORING else MODE_CLIENT
        procs[name] = subprocess.Popen(
            [sys.executable, "-m", "pelea.cli", "-c", args.config, "-n", name, "-t", str(int(t)),
             "-m", str(mode)], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        threading.Thread(target=_pump, args=(procs[name], name), daemon=True).start()
    monitors = [n for n in order if config.node_type(n) == NodeType.MONITORING]
    stop = []
    signal.signal(signal.SIGTERM, lambda *_: stop.append(1))
    try:
        while not stop and any(p.poll() is None for p in procs.values()):
            if monitors and procs[monitors[0]].poll() is not None:
                break
            time.sleep(0.2)
    except KeyboardInterrupt:
        pass
    deadline = time.monotonic() + 10
    for name, p in procs.items():           # after STOP the others end by themselves
        while p.poll() is None and time.monotonic() < deadline:
            time.sleep(0.1)
        if p.poll() is None:
            p.terminate()
            try:
                p.wait(5)
            except subprocess.TimeoutExpired:
                p.kill()
    if monitors:
        return procs[monitors[0]].returncode
    return max(p.returncode for p in procs.values())



if __name__ == "__main__":
    sys.exit(main())
