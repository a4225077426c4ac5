"""The hub's request ids and heartbeats (pelea.transport), over real ZeroMQ sockets: a reply
meant for an earlier hub is left out, and a hub that takes over a mission takes in the nodes
it hears heartbeats from."""
import time

import pytest

from pelea.core import Message, Msg, NodeType
from pelea.transport import Client, Hub, free_port


@pytest.fixture
def hub_and_client():
    port = free_port()
    hub = Hub("127.0.0.1", port, "M1", log=lambda text: None)
    client = Client("127.0.0.1", port, "L2H", NodeType.LOW_TO_HIGH)
    yield hub, client
    client.close()
    hub.close()


def messages(hub, seconds):
    """What the hub takes in within seconds (heartbeats only update it)."""
    out, deadline = [], time.monotonic() + seconds
    while time.monotonic() < deadline:
        m = hub.receive(0.1)
        if m is not None:
            out.append(m)
    return out


def test_a_reply_to_a_request_this_hub_never_sent_is_left_out(hub_and_client):
    hub, client = hub_and_client
    client.register()
    assert [m.type for m in messages(hub, 1.0)] == [Msg.REGISTER]
    hub.send("L2H", Message(int(Msg.TRANSLATELTH), "M1", int(NodeType.MONITORING), "L2H",
                            int(NodeType.LOW_TO_HIGH), "<state/>"))
    request = client.receive(2.0)
    assert request.request.startswith(hub.session + "-")
    client.send(Msg.TRANSLATELTH_RES, "<old/>", answers="0badcafe-7")      # an earlier hub's
    client.send(Msg.TRANSLATELTH_RES, "<new/>", answers=request.request)
    got = messages(hub, 1.0)
    assert [m.content for m in got] == ["<new/>"] and hub.stale == 1
    assert request.request not in hub.outstanding


@pytest.mark.parametrize("takes_over", [False, True])
def test_only_a_hub_that_takes_over_a_mission_joins_nodes_by_their_heartbeat(hub_and_client,
                                                                          takes_over):
    hub, _ = hub_and_client        # the client never registers with this hub
    hub.join_by_heartbeat = takes_over
    messages(hub, 1.6)             # a heartbeat at least (one a second)
    assert hub.nodes == ({"L2H": NodeType.LOW_TO_HIGH} if takes_over else {})
