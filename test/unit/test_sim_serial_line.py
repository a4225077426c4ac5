"""The simulator's serial line fault (RobotPort.close_line, SimServer.close_serial_line): the
pty and its link go, and come back; a bad request is an error naming what is wrong."""
import os

import pytest


def test_a_closed_serial_line_is_gone_until_it_opens_again(tmp_path):
    from p3dx_sokoban.sim.server import RobotPort, SimServer
    link = str(tmp_path / "player_01")
    port = RobotPort(link)
    try:
        port.close_line()
        assert not os.path.lexists(link) and port.fds() == []
        port.write(b"\xfa\xfb")                 # nothing to write to: dropped, no error
        port.open_line()
        assert os.path.exists(os.readlink(link)) and port.fds() == [port.master]
        server = SimServer(None, {}, {"player-01": port})
        with pytest.raises(ValueError, match="no robot player-02"):
            server.close_serial_line("player-02", 2.0)
        with pytest.raises(ValueError, match="0-60 s"):
            server.close_serial_line("player-01", 0.0)
    finally:
        port.close()
    assert not os.path.lexists(link)
