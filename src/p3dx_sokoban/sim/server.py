"""The simulator's I/O, without ROS: each robot's serial end is a pty whose slave device is
linked at a stable path (PTY_DIR/ROBOT), and optionally a TCP port (8101 + i, as MobileSim);
one loop steps the world in real time and carries bytes between the ports and the robots.

  python3 -m p3dx_sokoban.sim --problem domains/experiment-2.pddl     (no ROS needed)
"""
import errno
import os
import pty
import random
import select
import socket
import termios
import time
import tty
from dataclasses import dataclass

DEFAULT_PTY_DIR = "/tmp/p3dx_sokoban"


# Well-framed packets (good checksum) that break the protocol, each sent once per robot:
MALFORMED = {
    "sync": "the first SYNC2 reply holds no name, class and subclass strings",
    "first_sip": "the first SIP after OPEN is 10 bytes long",
    "sonar": "the first SIP after SONAR 1 says 16 sonar readings but holds 35 bytes (as the "
             "robot maker's simulator sends)",
    "tcp_close": "the simulator closes a TCP client's connection 2 s after its OPEN",
    "bad_checksums": "from 1 s to 3 s after the first OPEN every SIP has a wrong checksum (a "
                     "line so noisy that nothing arrives intact)",
}


@dataclass
class SerialFaults:
    corrupt: float = 0.0     # probability that a byte is replaced by a random one
    drop: float = 0.0        # probability that a byte is lost
    seed: int = 2
    malformed: tuple = ()    # names from MALFORMED

    def __post_init__(self):
        unknown = sorted(set(self.malformed) - set(MALFORMED))
        if unknown:
            raise ValueError("unknown malformed packet fault(s) %s: choose from %s"
                             % (", ".join(unknown), ", ".join(sorted(MALFORMED))))

    def apply(self, data, rng):
        if not (self.corrupt or self.drop) or not data:
            return data
        out = bytearray()
        for b in data:
            r = rng.random()
            if r < self.drop:
                continue
            if r < self.drop + self.corrupt:
                b = rng.randrange(256)
            out.append(b)
        return bytes(out)


class RobotPort:
    """One robot's serial end: a pty (and an optional TCP listener). Bytes from whichever
    transport spoke last are answered there."""

    def __init__(self, link_path, tcp_port=None, tcp_host="127.0.0.1"):
        self.link_path = link_path
        self.master = self.slave = None
        self.open_line()
        self.listener = None
        self.client = None
        self.active = "pty"
        if tcp_port:
            self.listener = socket.create_server((tcp_host, tcp_port), reuse_port=False)
            self.listener.setblocking(False)

    def open_line(self):
        """A new pty behind link_path."""
        self.master, self.slave = pty.openpty()
        # raw, no echo, before any client opens it (else our SIPs would be echoed back)
        tty.setraw(self.slave, termios.TCSANOW)
        tty.setraw(self.master, termios.TCSANOW)
        os.set_blocking(self.master, False)
        self.slave_path = os.ttyname(self.slave)
        os.makedirs(os.path.dirname(self.link_path) or ".", exist_ok=True)
        tmp = "%s.%d.tmp" % (self.link_path, os.getpid())
        os.symlink(self.slave_path, tmp)
        os.replace(tmp, self.link_path)       # atomic: a driver never sees a missing link

    def close_line(self):
        """The serial line is gone, as when a USB-serial adapter drops out: the pty closes
        (the client's reads and writes fail) and its link goes until open_line()."""
        for fd in (self.master, self.slave):
            try:
                os.close(fd)
            except (OSError, TypeError):
                pass
        self.master = self.slave = None
        try:
            if os.path.islink(self.link_path) and os.readlink(self.link_path) == self.slave_path:
                os.unlink(self.link_path)
        except OSError:
            pass

    def fds(self):
        fds = [self.master] if self.master is not None else []
        if self.listener:
            fds.append(self.listener)
        if self.client:
            fds.append(self.client)
        return fds

    def handle_readable(self, fd):
        """Bytes that arrived on fd (b"" if none), accepting a new TCP client if asked."""
        if fd is self.listener:
            client, _ = self.listener.accept()
            client.setblocking(False)
            client.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
            if self.client:
                self.client.close()
            self.client = client
            return b""
        if fd is self.client:
            try:
                data = self.client.recv(4096)
            except (BlockingIOError, InterruptedError):
                return b""
            except OSError:
                data = b""
            if not data:
                self.client.close()
                self.client = None
                self.active = "pty"
                return None                    # the TCP client went away
            self.active = "tcp"
            return data
        try:
            data = os.read(self.master, 4096)
        except BlockingIOError:
            return b""
        except OSError as e:
            if e.errno == errno.EIO:           # no client has the slave open
                return b""
            raise
        self.active = "pty"
        return data

    def write(self, data):
        """Best effort, never blocking: a client that does not read loses bytes, as a serial
        line would."""
        if not data:
            return
        try:
            if self.active == "tcp" and self.client:
                self.client.send(data)
            elif self.master is not None:
                os.write(self.master, data)
        except (BlockingIOError, BrokenPipeError, ConnectionError, OSError):
            pass

    def drop_client(self):
        """Close the TCP client's connection from this end (a remote close, to the client)."""
        if self.client:
            self.client.close()
            self.client = None
            self.active = "pty"

    def close(self):
        self.close_line()
        for s in (self.listener, self.client):
            if s:
                s.close()


class SimServer:
    def __init__(self, world, robots, ports, dt=0.01, serial_faults=None, log=print):
        """robots: {name: ArcosRobot}; ports: {name: RobotPort}."""
        self.world = world
        self.robots = robots
        self.ports = ports
        self.dt = dt
        self.faults = serial_faults or SerialFaults()
        self.rng = random.Random(self.faults.seed)
        self.log = log
        self._fd_owner = {}
        self._tcp_closed = set()            # robots whose TCP client the fault has closed
        self._lines_closed = {}             # robot -> (world) time its serial line reopens
        self._line_requests = []            # (robot, seconds) asked for from other threads
        self.started = time.monotonic()     # the wall clock's monotonic time at world time 0

    def run(self, should_stop=lambda: False, on_step=None):
        """Real-time loop until should_stop(); on_step(world) after each physics step."""
        self.started = time.monotonic()
        while not should_stop():
            self.poll(max(0.0, self.started + self.world.time + self.dt - time.monotonic()))
            now = time.monotonic() - self.started
            steps = 0
            while self.world.time + self.dt <= now and steps < 20:
                self.world.step(self.dt)
                steps += 1
                for name, robot in self.robots.items():
                    self.ports[name].write(self.faults.apply(robot.tick(self.world.time),
                                                             self.rng))
                    self._tcp_close_fault(name)
                if on_step:
                    on_step(self.world)
            if steps == 20:                     # far behind (suspended?): do not race
                self.started = time.monotonic() - self.world.time
            self._serial_line_faults()

    def close_serial_line(self, name, seconds):
        """Close robot name's serial line for seconds (safe from any thread: the loop does
        it). The robot goes on alone; its watchdog stops it."""
        if name not in self.ports:
            raise ValueError("no robot %s (robots: %s)" % (name, ", ".join(sorted(self.ports))))
        if not 0 < seconds <= 60:
            raise ValueError("a serial line is closed for 0-60 s, not %s" % seconds)
        self._line_requests.append((name, seconds))

    def _serial_line_faults(self):
        while self._line_requests:
            name, seconds = self._line_requests.pop(0)
            if name not in self._lines_closed:
                self.log("%s: serial line closed for %.1f s" % (name, seconds))
                self.ports[name].close_line()
            self._lines_closed[name] = self.world.time + seconds
        for name, until in list(self._lines_closed.items()):
            if self.world.time >= until:
                del self._lines_closed[name]
                self.ports[name].open_line()
                self.log("%s: serial line open again" % name)

    def _tcp_close_fault(self, name):
        port, robot = self.ports[name], self.robots[name]
        if ("tcp_close" in self.faults.malformed and name not in self._tcp_closed
                and port.client and port.active == "tcp" and robot.opened_at is not None
                and self.world.time - robot.opened_at >= 2.0):
            self._tcp_closed.add(name)
            self.log("%s: closing the TCP client's connection (fault tcp_close)" % name)
            port.drop_client()
            robot.close()

    def poll(self, timeout):
        owners = {}
        for name, port in self.ports.items():
            for fd in port.fds():
                owners[fd] = (name, port)
        readable, _, _ = select.select(list(owners), [], [], timeout)
        for fd in readable:
            name, port = owners[fd]
            data = port.handle_readable(fd)
            if data is None:                    # a TCP client left: as if it sent CLOSE
                self.robots[name].close()
                continue
            data = self.faults.apply(data, self.rng)
            if data:
                # commands take the time they arrived, finer than the physics step (the
                # start skew of two robots' joint push is measured from it)
                now = max(self.world.time, time.monotonic() - self.started)
                port.write(self.faults.apply(self.robots[name].receive(data, now), self.rng))

    def close(self):
        for port in self.ports.values():
            port.close()
