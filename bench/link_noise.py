#!/usr/bin/env python3
"""Benchmark of the serial link under byte corruption (not a test), in simulated time with no
I/O: the simulated robot's SIPs go through the simulator's serial faults into the driver's
deframer. Prints, per corruption rate and with sonar off/on: the SIPs' mean length, how many
SIPs arrive, how many a uniform byte error rate must cost (1 - (1 - p)^length), how many
arrived intact but were still lost (swallowed by the deframer: should be 0), how many false
packets passed the checksum, and how often the link goes 1 s without a valid SIP, per hour.

  source env.bash && python bench/link_noise.py [--hours 1] [--rates 0.001,0.005,0.01]
"""
import argparse
import random
import statistics

from pelea.sokoban import read_map
from p3dx_sokoban.p2os import codec
from p3dx_sokoban.sim.arcos import ArcosRobot
from p3dx_sokoban.sim.server import SerialFaults
from p3dx_sokoban.sim.world import World

DT = 0.01
ROOM = "\n".join(["#" * 12] + ["#" + " " * 10 + "#"] * 4 + ["#    @     #"] + ["#" * 12])


def run(rate, sonar, seconds, seed):
    world = World(read_map(ROOM))
    arcos = ArcosRobot(world.robots["player-01"], world, name="player_01", watchdog=0)
    now = 0.0
    for step in (codec.SYNC0, codec.SYNC1, codec.SYNC2, codec.OPEN):
        arcos.receive(codec.command(step), now)
    arcos.receive(codec.command(codec.ENABLE, 1) + codec.command(codec.SONAR, int(sonar)), now)
    # a slow circle: every SIP differs from the one before
    arcos.receive(codec.command(codec.VEL, 100) + codec.command(codec.RVEL, 20), now)
    faults, rng = SerialFaults(corrupt=rate, seed=seed), random.Random(seed)
    deframer = codec.Deframer()
    sent, intact, lengths, received = [], [], [], []
    for _ in range(int(seconds / DT)):
        world.step(DT)
        now += DT
        data = arcos.tick(now)
        if not data:
            continue
        noisy = faults.apply(data, rng)
        sent.append(data)
        intact.append(noisy == data)
        lengths.append(len(data))
        for packet in deframer.feed(noisy):
            received.append(codec.frame(bytes([packet.type]) + packet.data))
    # which SIPs arrived: match the received packets to the sent ones, in order
    # (a packet that matches none of the next SIPs is a false one: corrupted bytes that still
    # made a valid checksum; the driver's plausibility check is what stops those)
    arrived = [False] * len(sent)
    i, false_packets = 0, 0
    for packet in received:
        match = next((j for j in range(i, min(i + 50, len(sent))) if sent[j] == packet), None)
        if match is None:
            false_packets += 1
            continue
        arrived[match] = True
        i = match + 1
    swallowed = sum(1 for a, ok in zip(arrived, intact) if ok and not a)
    gaps, run_length = [], 0
    for a in arrived:
        run_length = 0 if a else run_length + 1
        if run_length == 10:          # 10 SIP cycles = 1 s without a valid SIP
            gaps.append(1)
    mean_length = statistics.mean(lengths)
    return {"sips": len(sent), "arrived": sum(arrived), "mean_length": mean_length,
            "expected_loss": 1 - (1 - rate) ** mean_length, "swallowed": swallowed,
            "false_packets": false_packets,
            "gaps_1s_per_hour": len(gaps) * 3600.0 / seconds}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--hours", type=float, default=1.0, help="simulated time per case")
    parser.add_argument("--rates", default="0.001,0.005,0.01")
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    print("%-7s %-5s %8s %6s %8s %9s %9s %6s %10s" % ("corrupt", "sonar", "SIPs", "bytes",
                                                       "lost", "expected", "swallowed",
                                                       "false", "1s gaps/h"))
    for rate in (float(r) for r in args.rates.split(",")):
        for sonar in (False, True):
            r = run(rate, sonar, args.hours * 3600, args.seed)
            print("%-7.3f %-5s %8d %6.1f %7.1f%% %8.1f%% %9d %6d %10.1f" % (
                rate, "on" if sonar else "off", r["sips"], r["mean_length"],
                100.0 * (1 - r["arrived"] / r["sips"]), 100.0 * r["expected_loss"],
                r["swallowed"], r["false_packets"], r["gaps_1s_per_hour"]))


if __name__ == "__main__":
    main()
