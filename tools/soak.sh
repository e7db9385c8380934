#!/usr/bin/env bash
# An hour of play (docs/service.md, "Soak"): kata run as the service runs it, for
# SECONDS (default 3600), while everything a kiosk meets happens at once, then checks.
#   tools/soak.sh [SECONDS] [BUILD_DIR]        BUILD_DIR default build/release
# Needs: the shared recordings (KATA_MOCAP_DIR, default ../shared/data/mocap), python3,
# and a build of kata (release by default; the dev build works, slower).
#
# What runs:
#   kata run   the packaged configuration's settings (tools/service/kata.toml: status,
#              stats, rate) with the kiosk and its control port, SCHED_FIFO and locked
#              memory where granted; source udp: (KMRK), sinks udp: + serial: (a pty)
#   kata send  a real recording (HDM05 dg's front kicks), looped, to the source port
#   kata display  on the UDP sink, drawing (SDL offscreen driver: no screen needed)
#   flood.py   1000 malformed datagrams a second at the marker and control ports
#              (truncated, wrong CRC, wrong count, forged tags, replays), and a signed
#              command (start, attract) every minute
#   every 10 s: kata run's RSS and open descriptors, and its status line
# Checks at the end (each printed PASS or FAIL; the exit code is 1 when any fails):
#   every period's packet out; 0 allocations after start on the frame path's threads;
#   0 drops; no growth of RSS or descriptors after the first minute; every malformed
#   marker datagram counted as bad input and every forged or replayed command refused
#   (less what the kernel itself dropped from a full socket buffer, counted by it);
#   every signed command accepted.
set -uo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-3600}
build=${2:-build/release}
kata=$build/tools/kata
data=${KATA_MOCAP_DIR:-../shared/data/mocap}
kick=$data/asfamc/hdm05_kickLFront
[ -x "$kata" ] || { echo "soak: no $kata (cmake --preset release && cmake --build --preset release)" >&2; exit 2; }
[ -d "$kick" ] || { echo "soak: the recordings are not at $data (set KATA_MOCAP_DIR)" >&2; exit 2; }
command -v python3 >/dev/null || { echo "soak: needs python3" >&2; exit 2; }

work=$(mktemp -d /tmp/kata-soak-XXXXXX)
echo "soak: $seconds s, $kata, work folder $work"
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done; wait 2>/dev/null; }
trap cleanup EXIT

free_port() { python3 -c 'import socket; s=socket.socket(socket.AF_INET, socket.SOCK_DGRAM); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])'; }
marker_port=$(free_port) control_port=$(free_port) display_port=$(free_port)

# The tables: HDM05 front kicks pooled over the actors but dg, whose take is replayed.
"$kata" train tests/plans/hdm05_kick_pooled_without_dg.toml --data-dir "$data" -o "$work/kick.tables" \
  --no-leave-one-out >"$work/train.log" 2>&1 || { echo "soak: kata train failed ($work/train.log)"; exit 1; }
markers=$("$kata" inspect "$work/kick.tables" | sed -n 's/^user *\([0-9]*\) markers.*/\1/p' | head -1)
(umask 077; python3 -c 'import os; print(os.urandom(32).hex())' >"$work/control.key")

python3 tools/soak/pty_drain.py "$work/serial.json" >"$work/pty" &
pids+=($!)
for _ in $(seq 50); do [ -s "$work/pty" ] && break; sleep 0.1; done
pty=$(head -1 "$work/pty")

cat >"$work/kata.toml" <<TOML
# tools/service/kata.toml's settings, with the soak's ports
tables = "$work/kick.tables"
source = "udp:127.0.0.1:$marker_port"
sink = ["udp:127.0.0.1:$display_port", "serial:$pty@115200"]
rate = 30.0
status = "stderr"
stats_s = 10.0
[kiosk]
enabled = true
[control]
bind = "127.0.0.1:$control_port"
peer = ["127.0.0.1"]
key = "$work/control.key"
TOML

SDL_VIDEODRIVER=offscreen "$kata" display --tables "$work/kick.tables" --listen "udp:127.0.0.1:$display_port" \
  >"$work/display.log" 2>&1 &
display_pid=$!
pids+=($display_pid)
"$kata" run --config "$work/kata.toml" >"$work/run.log" 2>&1 &
run_pid=$!
pids+=($run_pid)
sleep 2
"$kata" send --from "$kick/HDM_dg_kickLFront1Reps_013_120.amc" --skeleton "$kick/HDM_dg.asf" \
  --tables "$work/kick.tables" --to "udp:127.0.0.1:$marker_port" --loop --duration-s "$seconds" >"$work/send.log" 2>&1 &
pids+=($!)
python3 tools/soak/flood.py --marker-port "$marker_port" --markers "$markers" --control-port "$control_port" \
  --key "$work/control.key" --kata "$kata" --rate 1000 --seconds "$seconds" --out "$work/flood.json" \
  >"$work/flood.log" 2>&1 &
flood_pid=$!
pids+=($flood_pid)

# Every 10 s: seconds, RSS kB, descriptors.
echo "t_s rss_kb fds" >"$work/resources.txt"
start=$(date +%s)
while kill -0 "$run_pid" 2>/dev/null && [ $(( $(date +%s) - start )) -lt "$seconds" ]; do
  rss=$(awk '/^VmRSS/{print $2}' /proc/$run_pid/status 2>/dev/null)
  fds=$(ls /proc/$run_pid/fd 2>/dev/null | wc -l)
  echo "$(( $(date +%s) - start )) $rss $fds" >>"$work/resources.txt"
  sleep 10
done
wait "$flood_pid"
# The kernel's own count of datagrams it dropped at kata's sockets (receive buffer full).
kernel_drops() { awk -v port=$(printf '%04X' "$1") 'NR > 1 { split($2, a, ":"); if (a[2] == port) print $NF }' /proc/net/udp | head -1; }
marker_kernel_drops=$(kernel_drops "$marker_port") control_kernel_drops=$(kernel_drops "$control_port")
kill -TERM "$run_pid"; wait "$run_pid"; run_status=$?
kill -TERM "$display_pid" 2>/dev/null
sleep 1
cleanup
trap - EXIT

# ---- checks
python3 - "$work" "$run_status" "${marker_kernel_drops:-0}" "${control_kernel_drops:-0}" <<'PY'
import json, re, sys
work, run_status, marker_kdrops, control_kdrops = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
log = open(work + "/run.log").read()
flood = json.load(open(work + "/flood.json"))
serial = json.load(open(work + "/serial.json"))
final = re.search(r"^final stats: (.*)$", log, re.M)
failed = []
def check(name, ok, detail):
    print("%s  %s: %s" % ("PASS" if ok else "FAIL", name, detail))
    if not ok: failed.append(name)
def figure(text, name):
    m = re.search(re.escape(name) + r" (\d+)", text)
    return int(m.group(1)) if m else -1
check("kata run ended cleanly on SIGTERM", run_status == 0 and final is not None, "exit %d" % run_status)
f = final.group(1) if final else ""
periods, out = figure(f, "of"), figure(f, "packets out")
check("every period's packet out", periods > 0 and out == periods, "%d of %d" % (out, periods))
alloc = re.search(r"^allocations after start: (\d+)", log, re.M)
check("0 allocations after start (frame path's threads)", alloc is not None and alloc.group(1) == "0",
      alloc.group(0) if alloc else "no line")
drops = {k: figure(f, k) for k in ("frame queue", "packet queue", "link")}
check("0 drops", all(v == 0 for v in drops.values()), str(drops))
for line in re.findall(r"^sink (\S+): packets (\d+) failures (\d+) queue drops (\d+)", log, re.M):
    check("sink %s lost nothing" % line[0], line[2] == "0" and line[3] == "0",
          "packets %s failures %s queue drops %s" % line[1:])
check("the serial line carried every packet", serial["frames"] >= periods, "%d COBS frames" % serial["frames"])
rows = [tuple(map(int, l.split())) for l in open(work + "/resources.txt").read().split("\n")[1:] if l.strip()]
warm = [r for r in rows if r[0] >= 60] or rows
if warm:
    rss0, rss1 = warm[0][1], max(r[1] for r in warm)
    fd0, fd1 = warm[0][2], max(r[2] for r in warm)
    check("no growth of RSS after the first minute", rss1 - rss0 <= 64, "%d kB at %d s, at most %d kB after (%d samples)"
          % (rss0, warm[0][0], rss1, len(warm)))
    check("no growth of descriptors", fd1 <= fd0, "%d at %d s, at most %d after" % (fd0, warm[0][0], fd1))
bad = figure(f, "bad input")
check("every malformed marker datagram counted", bad + marker_kdrops >= flood["marker_total"],
      "bad input %d + kernel drops %d of %d sent %s" % (bad, marker_kdrops, flood["marker_total"], flood["marker"]))
status_lines = re.findall(r"control accepted (\d+) rejected (\d+)", log)
accepted, rejected = (int(status_lines[-1][0]), int(status_lines[-1][1])) if status_lines else (-1, -1)
check("every forged, replayed or truncated command refused", rejected + control_kdrops >= flood["control_total"],
      "rejected %d + kernel drops %d of %d sent %s" % (rejected, control_kdrops, flood["control_total"], flood["control"]))
check("every signed command accepted", accepted == flood["commands_sent"],
      "accepted %d of %d" % (accepted, flood["commands_sent"]))
print("soak: %s (%s)" % ("PASSED" if not failed else "FAILED: " + ", ".join(failed), work))
sys.exit(1 if failed else 0)
PY
