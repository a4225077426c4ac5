"""A simulated robot wired straight to the driver's logic, in simulated time and without I/O:
World + ArcosRobot on one side, DriverCore on the other, packets passed by hand. For tests of
the move logic and for benchmarks that need many moves fast; the real thing (ptys, nodes)
is tested in test/ros."""
from p3dx_sokoban.control.moves import Odom, front_range
from p3dx_sokoban.p2os import codec
from p3dx_sokoban.p2os.driver_core import DriverCore, DriverSettings
from p3dx_sokoban.p2os.params import P3DX_SH
from p3dx_sokoban.sim.arcos import ArcosRobot
from p3dx_sokoban.sim.world import World


class LoopbackRobot:
    def __init__(self, grid, name=None, faults=None, dt=0.01):
        self.world = World(grid, faults=faults)
        name = name or next(iter(self.world.robots))
        self.robot = self.world.robots[name]
        self.arcos = ArcosRobot(self.robot, self.world)
        self.core = DriverCore(P3DX_SH, DriverSettings(cmd_vel_timeout=0))
        self.deframer = codec.Deframer()
        self.dt = dt
        self.now = 0.0
        self.reading = None
        self.reading_time = 0.0
        for cmd in (codec.SYNC0, codec.SYNC1, codec.SYNC2, codec.OPEN):
            self.send(codec.command(cmd))
        self.send(codec.command(codec.ENABLE, 1))
        self.send(codec.command(codec.SONAR, 1))          # as the driver does after OPEN
        self.run(0.3)

    def send(self, packet):
        self.arcos.receive(packet, self.now)

    def drive(self, linear, angular):
        """A cmd_vel, through the driver's logic."""
        self.core.on_cmd_vel(linear, angular, self.now)

    def run(self, seconds):
        for _ in range(max(1, int(round(seconds / self.dt)))):
            self.world.step(self.dt)
            self.now += self.dt
            for packet in self.core.due_commands(self.now):
                self.send(packet)
            for p in self.deframer.feed(self.arcos.tick(self.now)):
                if p.type in codec.SIP_TYPES:
                    reading = self.core.on_sip(codec.decode_sip(p), self.now)
                    if reading is not None:
                        self.reading, self.reading_time = reading, self.now

    def odom(self):
        r = self.reading
        return Odom(r.x, r.y, r.yaw, r.linear, r.angular, self.reading_time,
                    front_range(r.sonar_ranges))

    def perform(self, move, period=0.02):
        """Run a move to its end, stepping it every period (as the Controller's loop).
        Returns (status, seconds)."""
        start = self.now
        while True:
            v, w, status = move.step(self.odom(), self.now)
            self.drive(v, w)
            if status != "running":
                return status, self.now - start
            self.run(period)
