#!/usr/bin/env python3
"""Benchmark of the mission key's cost (not a test): what authentication adds per connection
and per request, on the real stack, and what CURVE adds to the hub's messages.

Bridge: one simulator with two robots; player_01's Controller has the mission key, player_02's
has none (loopback only). For each, --connections connections by PELEA's BridgeClient (the
handshake alone, hello to verified hello, and the whole connection up to the first report),
then --requests stand_still requests on one connection (a request's round trip, the same code
path once the handshake is over).
Hub: one Hub and one Client in this process, with and without the key: --requests round
trips of a message the size of a plan request (8 KB).

  source env.bash && python bench/auth.py [--connections 200] [--requests 300]
"""
import argparse
import os
import statistics
import tempfile
import time

from common import free_port, roslaunch, start_master, stop_launches, write_world

TWO_ROBOTS = "\n".join(["#" * 9, "#@     @#", "#" * 9])


def ms(values):
    values = sorted(values)
    return "%7.3f %7.3f %7.3f" % (1000 * statistics.mean(values),
                                  1000 * values[len(values) // 2],
                                  1000 * values[int(len(values) * 0.95)])


def connect(port, key, deadline=60.0):
    from pelea.bridge import BridgeClient
    give_up = time.monotonic() + deadline
    while True:
        try:
            return BridgeClient("127.0.0.1", port, "BENCH", key=key, connect_timeout=5)
        except OSError:
            if time.monotonic() > give_up:
                raise
            time.sleep(0.5)


def bridge_figures(ports, key, connections, requests):
    """{True: (handshakes, connections, round trips) with the key, False: without}; the two
    Controllers are measured in turn, so that both see the same machine load."""
    sides = {True: (ports["player_01"], key), False: (ports["player_02"], None)}
    figures = {keyed: ([], [], []) for keyed in sides}
    for port, k in sides.values():
        connect(port, k).finish()                        # the stack is up, motors on
    for _ in range(connections):
        for keyed, (port, k) in sides.items():
            started = time.monotonic()
            client = connect(port, k)
            figures[keyed][1].append(time.monotonic() - started)
            figures[keyed][0].append(client.handshake_seconds)
            client.finish()
    clients = {keyed: connect(port, k) for keyed, (port, k) in sides.items()}
    for _ in range(requests):
        for keyed, client in clients.items():
            started = time.monotonic()
            assert client.stand_still().ok
            figures[keyed][2].append(time.monotonic() - started)
    for client in clients.values():
        client.finish()
    return figures


def hub_figures(key, requests):
    from pelea.core import Message, Msg, NodeType
    from pelea.transport import Client, Hub
    port = free_port()
    hub = Hub("127.0.0.1", port, "M1", key=key)
    client = Client("127.0.0.1", port, "DS1", NodeType.DECISION_SUPPORT, key=key)
    started = time.monotonic()
    client.register()
    while hub.receive(1.0) is None:
        pass
    registered = time.monotonic() - started
    content = "x" * 8192
    trips = []
    try:
        for _ in range(requests):
            started = time.monotonic()
            hub.send("DS1", Message(int(Msg.GETPLANINFO), "M1", int(NodeType.MONITORING), "DS1",
                                    int(NodeType.DECISION_SUPPORT), content))
            reply = None
            while reply is None:
                reply = client.receive(5.0)
            client.send(Msg.GETPLANINFO_RES, content)
            answer = None
            while answer is None:
                answer = hub.receive(5.0)
            trips.append(time.monotonic() - started)
    finally:
        client.close()
        hub.close()
    return registered, trips


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--connections", type=int, default=200)
    parser.add_argument("--requests", type=int, default=300)
    args = parser.parse_args()
    from pelea import keys

    work = tempfile.mkdtemp(prefix="bench-auth-")
    key_file = os.path.join(work, keys.FILE_NAME)
    key = keys.create(key_file)
    master = start_master()
    ports = {"player_01": free_port(), "player_02": free_port()}
    launches = [roslaunch("simulator.launch", "problem:=" + write_world(TWO_ROBOTS, work),
                          "pty_dir:=%s/pty" % work)]
    launches.append(roslaunch("robot.launch", "robot:=player_01", "port:=%s/pty/player_01" % work,
                              "bridge_port:=%d" % ports["player_01"], "key_file:=" + key_file))
    launches.append(roslaunch("robot.launch", "robot:=player_02", "port:=%s/pty/player_02" % work,
                              "bridge_port:=%d" % ports["player_02"]))
    try:
        figures = bridge_figures(ports, key, args.connections, args.requests)
        with_key, without = figures[True], figures[False]
    finally:
        stop_launches(launches)
        master.terminate()
        master.wait(10)
    hub_without = hub_figures(None, args.requests)
    hub_with = hub_figures(key, args.requests)

    print("== bridge, real stack: %d connections, %d stand_still requests each "
          "(ms: mean, median, p95)" % (args.connections, args.requests))
    print("%-34s %-23s %-23s" % ("", "mission key (v2, HMAC)", "no key (loopback only)"))
    for i, what in enumerate(("handshake (hello .. verified hello)",
                              "connection up to the first report", "request round trip")):
        print("%-34s %-23s %-23s" % (what, ms(with_key[i]), ms(without[i])))
    added = statistics.mean(with_key[0]) - statistics.mean(without[0])
    per_request = statistics.mean(with_key[2]) - statistics.mean(without[2])
    print("handshake added by authentication: %.3f ms per connection (mean); per request: "
          "%+.3f ms" % (1000 * added, 1000 * per_request))
    print("== hub, %d round trips of 8 KB (ms: mean, median, p95)" % args.requests)
    print("%-34s %-23s %-23s" % ("", "CURVE (mission key)", "plain TCP"))
    print("%-34s %7.3f %-15s %7.3f" % ("registration", 1000 * hub_with[0], "",
                                       1000 * hub_without[0]))
    print("%-34s %-23s %-23s" % ("round trip", ms(hub_with[1]), ms(hub_without[1])))


if __name__ == "__main__":
    main()
