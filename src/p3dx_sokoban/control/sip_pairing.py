"""Which sonar reading goes with which pose in the Sensors node (pure logic, no ROS).

The driver publishes a SIP's pose and its sonar on two topics, with the SIP's stamp on both,
and they reach the Sensors node over two connections, in either order. A pose sent on at once
with the latest sonar then carries, more often than not, the sonar of the SIP before: 100 ms
older than the localiser assumes, 30 mm of a move at 0.3 m/s, which it took for odometry that
counts too far (seen: a translation scale of 0.989 learnt on exact odometry, and a push 25 mm
past its cell). So, once a sonar has come with the stamp of a pose (the driver stamps both
with the SIP's time), a pose waits for the sonar of its own stamp, at most `wait` s, and goes
with the latest sonar after that. A driver whose stamps never match (the C++ p2os_driver
stamps each topic when it publishes it) is never waited for.
"""


class SipPairing:
    def __init__(self, wait=0.05):
        self.wait = wait
        self.sonar = None           # the latest sonar reading
        self.sonar_stamp = None     # and its stamp
        self.pending = None         # (pose, its stamp, when it came): waiting for its sonar
        self.stamps_match = False   # a sonar has come with the stamp of a pose
        self.last_pose_stamp = None

    def on_sonar(self, sonar, stamp):
        """A sonar reading of the given stamp; returns [(pose, sonar)] to send on now."""
        self.sonar, self.sonar_stamp = sonar, stamp
        if stamp == self.last_pose_stamp:
            self.stamps_match = True
        if self.pending is not None and stamp == self.pending[1]:
            return self.flush()
        return []

    def on_pose(self, pose, stamp, now):
        """A pose of the given stamp, at time now; returns [(pose, sonar)] to send on now (a
        pose still waiting for its sonar goes first, with the latest one)."""
        out = self.flush()
        self.last_pose_stamp = stamp
        if self.stamps_match and self.sonar_stamp != stamp:
            self.pending = (pose, stamp, now)
            return out
        return out + [(pose, self.sonar)]

    def due(self, now):
        """[(pose, sonar)] of a pose that has waited `wait` s for its sonar, with the latest
        one; or []."""
        if self.pending is not None and now - self.pending[2] >= self.wait:
            return self.flush()
        return []

    def flush(self):
        if self.pending is None:
            return []
        pose = self.pending[0]
        self.pending = None
        return [(pose, self.sonar)]
