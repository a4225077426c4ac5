"""Motion's sending policy (p3dx_sokoban.control.command_rate), on a clock the test steps."""
import pytest

from p3dx_sokoban.control.command_rate import STAND_STILL, CommandRate


def sent_times(policy, start, end, tick):
    """Tick the policy's clock from start to end like Motion's loop; the times it sent at."""
    times, now = [], start
    while now < end - 1e-9:
        if policy.due(now) is not None:
            times.append(round(now, 6))
        now += tick
    return times


def test_standing_still_is_repeated_only_as_a_keep_alive():
    policy = CommandRate(rate=20, idle_rate=4, move_timeout=1)
    times = sent_times(policy, 0.0, 2.0, 0.05)
    assert times[0] == 0.0                     # the first tick says "stand still" at once
    assert len(times) == 8                     # 4 Hz over 2 s, not 40
    gaps = [b - a for a, b in zip(times, times[1:])]
    assert max(gaps) < 0.5                     # inside the driver's cmd_vel timeout


def test_a_movement_is_sent_at_once_and_repeated_at_the_full_rate():
    policy = CommandRate(rate=20, idle_rate=4, move_timeout=1)
    policy.due(0.0)
    assert policy.on_move(0.3, 0.0, 0.01) == (0.3, 0.0)       # not at the next tick
    assert policy.on_move(0.3, 0.0, 0.02) is None             # the same again: not twice
    times = sent_times(policy, 0.05, 1.0, 0.05)
    # the tick at 0.05 s is too soon after 0.01 s; then every tick until 1.02 s (move_timeout
    # after the movement was last heard)
    assert times == [round(0.1 + 0.05 * i, 6) for i in range(18)]
    assert all(policy.current(t) == (0.3, 0.0) for t in times)


def test_a_silent_move_becomes_stand_still_which_goes_out_at_once():
    policy = CommandRate(rate=20, idle_rate=4, move_timeout=1)
    policy.on_move(0.0, 0.5, 0.0)
    assert policy.due(1.0) == (0.0, 0.5)
    assert policy.due(1.05) == STAND_STILL      # 1.05 s after move last spoke
    assert policy.due(1.1) is None              # and then only every 0.25 s
    assert policy.due(1.3) == STAND_STILL


def test_a_movement_whose_sender_is_gone_becomes_stand_still_at_once():
    policy = CommandRate(rate=20, idle_rate=4, move_timeout=1)
    policy.on_move(0.3, 0.0, 0.0)
    policy.sender_gone()                        # well inside move_timeout
    assert policy.due(0.02, only_if_changed=True) == STAND_STILL
    assert policy.current(0.02) == STAND_STILL


def test_move_timeout_zero_holds_the_movement_forever():
    policy = CommandRate(rate=20, idle_rate=4, move_timeout=0)
    policy.on_move(0.2, 0.0, 0.0)
    assert policy.due(100.0) == (0.2, 0.0)


def test_a_stop_from_move_goes_out_at_once():
    policy = CommandRate(rate=20, idle_rate=4, move_timeout=1)
    policy.on_move(0.3, 0.0, 0.0)
    assert policy.on_move(0.0, 0.0, 0.01) == STAND_STILL


@pytest.mark.parametrize("rate, idle_rate, timeout", [(0, 4, 1), (20, -1, 1), (20, 4, -1)])
def test_nonsense_rates_are_refused_by_name(rate, idle_rate, timeout):
    with pytest.raises(ValueError, match="rate"):
        CommandRate(rate=rate, idle_rate=idle_rate, move_timeout=timeout)
