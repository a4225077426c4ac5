"""The Sensors node's pairing of each pose with the sonar of its own SIP."""
from p3dx_sokoban.control.sip_pairing import SipPairing


def test_a_pose_waits_for_the_sonar_of_its_own_sip_once_the_driver_stamps_both_alike():
    p = SipPairing(wait=0.05)
    # the first pose goes on at once: nothing says yet that the stamps match
    assert p.on_pose("pose 1", 1.0, 10.0) == [("pose 1", None)]
    assert p.on_sonar("sonar 1", 1.0) == []          # its own sonar, late: stamps match
    # from now on a pose waits for its own sonar, not the one of the SIP before
    assert p.on_pose("pose 2", 1.1, 10.1) == []
    assert p.on_sonar("sonar 2", 1.1) == [("pose 2", "sonar 2")]
    # a sonar that came first is there when its pose comes
    assert p.on_sonar("sonar 3", 1.2) == []
    assert p.on_pose("pose 3", 1.2, 10.2) == [("pose 3", "sonar 3")]


def test_a_sonar_that_does_not_come_holds_its_pose_no_longer_than_the_wait():
    p = SipPairing(wait=0.05)
    p.on_pose("pose 1", 1.0, 10.0)
    p.on_sonar("sonar 1", 1.0)
    assert p.on_pose("pose 2", 1.1, 10.1) == []
    assert p.due(10.14) == []
    assert p.due(10.151) == [("pose 2", "sonar 1")]
    assert p.due(10.2) == []                         # sent once
    # and a next pose sends a waiting one on first, in order
    p.on_pose("pose 3", 1.2, 10.2)
    assert p.on_pose("pose 4", 1.3, 10.25) == [("pose 3", "sonar 1")]


def test_a_driver_whose_stamps_never_match_is_never_waited_for():
    # the C++ p2os_driver stamps each topic as it publishes it
    p = SipPairing(wait=0.05)
    for k in range(5):
        assert p.on_sonar("sonar %d" % k, 1.0 + 0.1 * k + 0.003) == []
        assert p.on_pose("pose %d" % k, 1.0 + 0.1 * k, 10.0 + 0.1 * k) == [
            ("pose %d" % k, "sonar %d" % k)]
    assert p.pending is None
