#!/usr/bin/env python3
"""The soak's serial display (tools/soak.sh): opens a pty pair, prints the slave's path
on stdout's first line, then reads the master until SIGTERM, counting COBS frames
(0x00-ended) and bytes; writes {"frames": N, "bytes": N} to the file named by argv[1]."""
import json
import os
import pty
import select
import signal
import sys
import tty

master, slave = pty.openpty()
tty.setraw(master)
print(os.ttyname(slave), flush=True)
frames = 0
total = 0
running = True


def stop(*_):
    global running
    running = False


signal.signal(signal.SIGTERM, stop)
while running:
    ready, _, _ = select.select([master], [], [], 0.5)
    if not ready:
        continue
    try:
        data = os.read(master, 65536)
    except OSError:
        break
    total += len(data)
    frames += data.count(b"\x00")
with open(sys.argv[1], "w") as f:
    json.dump({"frames": frames, "bytes": total}, f)
