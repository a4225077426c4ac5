"""pelea-launch -c configuration.xml: every node of a PELEA configuration, each its own
process, Monitoring first (RF-001); --only NAMES starts some (the Execution of a second PC).
It supervises them: a node that dies (exits with a failure or is killed) is started again,
up to GENERAL.RESTARTS times per node (default 3; 0: never), with the reason logged;
Monitoring gives the restarted node again what it lost. Monitoring itself is started again
only when its journal (OUTPUT_DIR/journal.jsonl) holds a mission without a result: the new
Monitoring resumes it; one that ended its run is not. Exits with Monitoring's status.
python3 -m pelea.launcher runs it too."""
import argparse
import os
import signal
import subprocess
import sys
import threading
import time

from . import journal
from .config import ConfigError, load
from .core import MODE_CLIENT, MODE_SERVER, NodeType


def _pump(proc, prefix):
    for line in proc.stdout:
        sys.stdout.write(line if line.startswith("[") else "[%s] %s" % (prefix, line))
        sys.stdout.flush()


def _say(text):
    print("[launch] %s" % text, flush=True)


def _why(code):
    """How a process ended, from its return code."""
    if code < 0:
        try:
            return "was killed by %s" % signal.Signals(-code).name
        except ValueError:
            return "was killed by signal %d" % -code
    return "died (exit %d)" % code


def _mission_unfinished(config):
    """Whether the configuration's journal holds a mission without a result (a Monitoring
    started again resumes it)."""
    output = config.path_value("GENERAL", "OUTPUT_DIR")
    path = os.path.join(output, journal.FILE_NAME) if output else None
    if not path or not os.path.exists(path):
        return False
    try:
        return journal.unfinished(journal.read(path)[0]) is not None
    except journal.JournalError as e:
        _say("the journal cannot be resumed: %s" % e)
        return False


def main(argv=None):
    parser = argparse.ArgumentParser(prog="pelea-launch",
                                     description="start every node of a PELEA configuration")
    parser.add_argument("-c", dest="config", required=True)
    parser.add_argument("--only", default="", help="comma-separated node names to start "
                        "(default: all; e.g. the Execution of a second PC)")
    args = parser.parse_args(argv)
    try:
        config = load(args.config)
        budget = config.integer("GENERAL", "RESTARTS", 3)
    except ConfigError as e:
        print("pelea-launch: %s" % e, file=sys.stderr)
        return 2
    names = [n for n in config.nodes if not args.only or n in args.only.split(",")]
    order = sorted(names, key=lambda n: config.node_type(n) != NodeType.MONITORING)
    monitors = [n for n in order if config.node_type(n) == NodeType.MONITORING]

    def start(name):
        t = config.node_type(name)
        mode = MODE_SERVER if t == NodeType.MONITORING else MODE_CLIENT
        proc = subprocess.Popen(
            [sys.executable, "-m", "pelea.cli", "-c", args.config, "-n", name, "-t", str(int(t)),
             "-m", str(mode)], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        threading.Thread(target=_pump, args=(proc, name), daemon=True).start()
        _say("started %s (pid %d)" % (name, proc.pid))
        return proc

    procs = {name: start(name) for name in order}
    restarts = dict.fromkeys(order, 0)
    stop = []
    signal.signal(signal.SIGTERM, lambda *_: stop.append(1))
    try:
        while not stop and any(p.poll() is None for p in procs.values()):
            for name, p in list(procs.items()):
                code = p.poll()
                # 0: it ended after STOP; a Monitoring whose run ended is not restarted
                if code in (None, 0) or restarts[name] > budget or (
                        name in monitors and not _mission_unfinished(config)):
                    continue
                if restarts[name] == budget:
                    _say("%s %s; it was restarted %d times already: not again" % (
                        name, _why(code), budget))
                    restarts[name] += 1
                    continue
                restarts[name] += 1
                _say("%s %s; restarting it (%d of %d)" % (name, _why(code), restarts[name],
                                                          budget))
                procs[name] = start(name)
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
    failed = {n: p.returncode for n, p in procs.items() if p.returncode}
    if failed:
        _say("ended with a failure: %s" % ", ".join(
            "%s %s" % (n, _why(c).split(" ", 1)[1] if c < 0 else "exit %d" % c)
            for n, c in sorted(failed.items())))
    if monitors:
        return procs[monitors[0]].returncode
    return max(p.returncode for p in procs.values())



if __name__ == "__main__":
    sys.exit(main())
