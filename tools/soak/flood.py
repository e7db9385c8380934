#!/usr/bin/env python3
"""The soak's flood (tools/soak.sh): malformed datagrams at kata run's marker and control
ports, RATE a second in all, until SECONDS pass; and the control commands a kiosk
operator sends, one a minute, alternating start and attract, each also replayed.

  flood.py --marker-port P --control-port C --key KEY --kata KATA --rate 1000 --seconds S --out counts.json

The marker port gets KMRK datagrams that kata must refuse (truncated, wrong CRC, wrong
count, bad magic, bad version); the control port gets datagrams that kata must refuse
(forged tags, replays of a command kata already accepted, truncated ones). Each kind is
counted and written to --out at the end, for soak.sh to compare with kata's counters.
"""
import argparse
import json
import os
import random
import socket
import struct
import subprocess
import time
import zlib


def kmrk(markers, crc_ok=True, magic=b"KMRK", version=1, count=None):
    count = markers if count is None else count
    body = magic + struct.pack("<BBHIQ", version, 0, count, random.getrandbits(32), time.monotonic_ns())
    body += struct.pack("<%df" % (3 * markers), *([100.0] * (3 * markers)))
    crc = zlib.crc32(body) & 0xFFFFFFFF
    if not crc_ok:
        crc ^= 0x5A5A5A5A
    return body + struct.pack("<I", crc)


def malformed_marker(markers):
    kind = random.choice(["truncated", "bad_crc", "bad_count", "bad_magic", "bad_version"])
    if kind == "truncated":
        return kind, kmrk(markers)[: random.randint(1, 23)]
    if kind == "bad_crc":
        return kind, kmrk(markers, crc_ok=False)
    if kind == "bad_count":
        return kind, kmrk(markers, count=markers + 1)  # a count its length does not have
    if kind == "bad_magic":
        return kind, kmrk(markers, magic=b"KMRX")
    return kind, kmrk(markers, version=9)


def signed_command(kata, key, command, capture):
    """A command signed by kata control, caught here before kata run sees it."""
    subprocess.run([kata, "control", command, "--key", key, "--to", "udp:127.0.0.1:%d" % capture.getsockname()[1]],
                   check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    data, _ = capture.recvfrom(256)
    return data


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--marker-port", type=int, required=True)
    p.add_argument("--markers", type=int, required=True, help="the tables' user markers (a valid count)")
    p.add_argument("--control-port", type=int, required=True)
    p.add_argument("--key", required=True)
    p.add_argument("--kata", required=True)
    p.add_argument("--rate", type=float, default=1000.0)
    p.add_argument("--seconds", type=float, required=True)
    p.add_argument("--command-every", type=float, default=60.0)
    p.add_argument("--out", required=True)
    a = p.parse_args()

    out = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    out.bind(("127.0.0.1", 0))  # a configured peer's address (kata accepts 127.0.0.1)
    capture = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    capture.bind(("127.0.0.1", 0))
    capture.settimeout(5.0)
    marker_to = ("127.0.0.1", a.marker_port)
    control_to = ("127.0.0.1", a.control_port)
    counts = {"marker": {}, "control": {}, "commands_sent": 0, "seconds": a.seconds}

    def bump(where, kind):
        counts[where][kind] = counts[where].get(kind, 0) + 1

    accepted = []  # commands already delivered: replaying them must be refused
    start = time.monotonic()
    next_command = start + 5.0
    command = "start"
    period = 1.0 / a.rate
    sent = 0
    while True:
        now = time.monotonic()
        if now - start >= a.seconds:
            break
        if now >= next_command:
            datagram = signed_command(a.kata, a.key, command, capture)
            out.sendto(datagram, control_to)
            counts["commands_sent"] += 1
            accepted.append(datagram)
            command = "attract" if command == "start" else "start"
            next_command += a.command_every
        # Two thirds at the marker port, one third at the control port.
        if sent % 3 != 2:
            kind, data = malformed_marker(a.markers)
            out.sendto(data, marker_to)
            bump("marker", kind)
        else:
            kind = random.choice(["forged", "truncated"] + (["replayed"] if accepted else []))
            if kind == "forged":
                data = b"KCTL" + struct.pack("<BBHQ", 1, 1, 0, time.time_ns()) + os.urandom(32)
            elif kind == "truncated":
                data = b"KCTL" + os.urandom(random.randint(0, 40))
            else:
                data = random.choice(accepted)
            out.sendto(data, control_to)
            bump("control", kind)
        sent += 1
        # Paced on the clock: behind schedule, send at once; ahead, sleep the difference.
        ahead = start + sent * period - time.monotonic()
        if ahead > 0:
            time.sleep(ahead)
    counts["marker_total"] = sum(counts["marker"].values())
    counts["control_total"] = sum(counts["control"].values())
    with open(a.out, "w") as f:
        json.dump(counts, f, indent=2)


if __name__ == "__main__":
    main()
