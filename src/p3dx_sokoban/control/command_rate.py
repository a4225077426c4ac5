"""When Motion sends the current movement on to `cmd_vel` (pure logic, no ROS).

- A new movement goes out at once.
- While the robot is to move, the movement is repeated at least every 1/rate s (the thesis
  sent it every 10 ms; a driver that stops hearing it stops the robot).
- While it is to stand still, "stand still" is repeated only every 1/idle_rate s. That is a
  keep-alive for a driver with a cmd_vel timeout (ours: 0.5 s), not a command: most of a
  mission a robot waits, and 20 zero twists a second are 40 % of a run's bag for nothing.
- A movement that `move` has not repeated for move_timeout s becomes "stand still"
  (0 = hold it forever, as the thesis did).
- A movement whose sender is gone (no publisher on `move` any more: the Controller died)
  becomes "stand still" at once: the robot does not drive on an order nobody stands by.
"""
from dataclasses import dataclass

STAND_STILL = (0.0, 0.0)


@dataclass
class CommandRate:
    rate: float = 20.0            # Hz while moving
    idle_rate: float = 4.0        # Hz while standing still
    move_timeout: float = 1.0     # s

    def __post_init__(self):
        if self.rate <= 0 or self.idle_rate <= 0 or self.move_timeout < 0:
            raise ValueError("rate %r and idle_rate %r must be > 0 and move_timeout %r >= 0"
                             % (self.rate, self.idle_rate, self.move_timeout))
        self.movement = STAND_STILL   # (linear, angular) as `move` last said
        self.heard = None             # when `move` last said it
        self.sent = None              # what went out last, and when
        self.sent_time = None

    def current(self, now):
        """The movement in force at `now`."""
        if self.move_timeout > 0 and self.heard is not None \
                and now - self.heard > self.move_timeout:
            return STAND_STILL
        return self.movement

    def on_move(self, linear, angular, now):
        """A `move` message. Returns the movement to send at once, or None."""
        self.movement, self.heard = (float(linear), float(angular)), now
        return self.due(now, only_if_changed=True)

    def sender_gone(self):
        """Nobody publishes on `move` any more: stand still from now on (due() sends it at
        once when the robot was moving)."""
        self.movement = STAND_STILL

    def due(self, now, only_if_changed=False):
        """The movement to send at `now`, or None when nothing is due yet. (A tenth of a
        period early counts as due: the caller's clock ticks with jitter.)"""
        movement = self.current(now)
        changed = movement != self.sent
        period = 1.0 / (self.idle_rate if movement == STAND_STILL else self.rate)
        if changed or (not only_if_changed and now - self.sent_time >= period * 0.9):
            self.sent, self.sent_time = movement, now
            return movement
        return None
