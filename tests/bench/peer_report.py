#!/usr/bin/env python3
"""The tables of docs/benchmarks.md "Peers side by side", from one kata_benchmarks run.

Usage: kata_benchmarks --benchmark_filter='...' --benchmark_repetitions=5 \
         --benchmark_out=peers.json --benchmark_out_format=json
       python3 tests/bench/peer_report.py peers.json > peers.md

Every figure is the median over the repetitions of the per-iteration CPU time (the
thread's CPU time, so that preemption by the other processes of a shared machine is not
counted); every ratio compares two medians of the same run. Growth: for each benchmark
family (its non-size arguments fixed) and each size argument, the runs that vary that
size with the other sizes at their most common value; the exponent is the least-squares
slope of log(cost) against log(size). Standard library only.
"""
import json
import math
import sys
from collections import Counter, defaultdict

SIZES = ("motions", "ref_frames", "markers", "repetitions")
# The size a growth is measured against, when a counter names it better than the argument.
SIZE_COUNTER = {"repetitions": "frames_per_motion"}
ISSUE_SIZE = {"motions": 10, "ref_frames": 100, "markers": 30}


def parse(run_name):
    parts = run_name.split("/")
    args = {}
    for part in parts[1:]:
        if ":" in part:
            key, value = part.split(":", 1)
            args[key] = int(value)
    return parts[0], args


def load(path):
    with open(path) as f:
        data = json.load(f)
    runs = {}
    for b in data["benchmarks"]:
        if b.get("run_type", "iteration") != "iteration":
            continue  # the medians are taken here, from the repetitions themselves
        name, args = parse(b.get("run_name", b["name"]))
        key = (name, tuple(sorted(args.items())))
        scale = {"ns": 1e-3, "us": 1.0, "ms": 1e3, "s": 1e6}[b.get("time_unit", "ns")]
        entry = runs.setdefault(key, {"name": name, "args": args, "label": b.get("label", ""),
                                      "cpu_us": [], "wall_us": [], "counters": {}})
        entry["cpu_us"].append(b["cpu_time"] * scale)
        entry["wall_us"].append(b["real_time"] * scale)
        for counter in ("frame_periods", "frame_periods_cpu", "frames_per_motion", "dimensions",
                        "database_frames", "truth_within_2", "p50_us", "p99_us"):
            if counter in b:
                entry["counters"][counter] = b[counter]
    for entry in runs.values():
        entry["cpu"] = median(entry["cpu_us"])
        entry["wall"] = median(entry["wall_us"])
    return data.get("context", {}), list(runs.values())


def median(values):
    s = sorted(values)
    n = len(s)
    return s[n // 2] if n % 2 else 0.5 * (s[n // 2 - 1] + s[n // 2])


def slope(points):
    xs = [math.log(x) for x, _ in points]
    ys = [math.log(y) for _, y in points]
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    sxx = sum((x - mx) ** 2 for x in xs)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx if sxx > 0 else float("nan")


def fmt(us):
    if us >= 1000:
        return f"{us / 1000:.2f} ms"
    if us >= 1:
        return f"{us:.2f} us"
    return f"{us * 1000:.0f} ns"


def spread(r):
    return f"{fmt(min(r['cpu_us']))} - {fmt(max(r['cpu_us']))}"


def find(runs, name, **args):
    for r in runs:
        if r["name"] == name and all(r["args"].get(k) == v for k, v in args.items()):
            return r
    return None


def side_by_side(runs):
    out = []
    at = dict(ISSUE_SIZE)
    step = {k: find(runs, "BM_FrameStep", recogniser=k, **at) for k in (0, 1, 2)}
    if step[0] and step[1]:
        out.append("### Frame step: instant matcher vs One Pass DP (10 motions x 3 primitives x 100 reference frames x 30 markers)\n")
        out.append("| recogniser | CPU per step (median) | min - max of the repetitions | per-step p50 / p99 (CPU) | ratio to instant |")
        out.append("|---|---|---|---|---|")
        for k in (0, 1, 2):
            r = step[k]
            if r:
                c = r["counters"]
                out.append(f"| {r['label']} | {fmt(r['cpu'])} | {spread(r)} | {c.get('p50_us', float('nan')):.1f} / "
                           f"{c.get('p99_us', float('nan')):.1f} us | {r['cpu'] / step[0]['cpu']:.2f} |")
        out.append("")
    index = {k: find(runs, "BM_IndexRetrieval", retriever=k, **at) for k in (0, 1, 2)}
    pose = {(f, kd): find(runs, "BM_PoseSearch", features=f, kd_tree=kd, **at) for f in (0, 1, 2) for kd in (0, 1)}
    base = index[2]
    if base:
        out.append("### Retrieval: regression index vs pose search (same 3000 actor frames, same queries)\n")
        out.append("| method | dimensions | CPU per query (median) | min - max of the repetitions | truth within 2 frames | cost / kata's predicted rule |")
        out.append("|---|---|---|---|---|---|")
        for k in (0, 1, 2):
            r = index[k]
            if r:
                out.append(f"| regression index, rule {r['label']} | 1 (y) | {fmt(r['cpu'])} | {spread(r)} | - | {r['cpu'] / base['cpu']:.2f} |")
        for (f, kd), r in sorted(pose.items()):
            if r:
                c = r["counters"]
                out.append(f"| pose search, {r['label']} | {int(c.get('dimensions', 0))} | {fmt(r['cpu'])} | {spread(r)} | "
                           f"{c.get('truth_within_2', float('nan')):.2f} | {r['cpu'] / base['cpu']:.0f} |")
        out.append("")
    kiosk = find(runs, "BM_KioskCalibration", motions=10)
    if kiosk:
        c = kiosk["counters"]
        out.append("### Kiosk calibration: training time against the 30 Hz frame period (33.3 ms)\n")
        out.append("| session | CPU (median) | min - max of the repetitions | wall (median) | CPU / frame period | wall / frame period |")
        out.append("|---|---|---|---|---|---|")
        out.append(f"| 10 motions x {int(c.get('frames_per_motion', 0))} frames (3.8 s), 1 take each, "
                   f"{kiosk['args'].get('markers')} markers | {fmt(kiosk['cpu'])} | {spread(kiosk)} | {fmt(kiosk['wall'])} | "
                   f"{kiosk['cpu'] / 33333.3:.1f} | {kiosk['wall'] / 33333.3:.1f} |")
        out.append("")
    return out


def growth(runs):
    families = defaultdict(list)
    for r in runs:
        kind = tuple((k, v) for k, v in sorted(r["args"].items()) if k not in SIZES)
        families[(r["name"], kind)].append(r)
    out = ["### Growth with motions, reference frames and markers\n",
           "Exponent b of cost ~ size^b (least squares on log-log); the sizes and the CPU medians it is fitted on.\n",
           "| benchmark | varied | others at | sizes | CPU medians | exponent b |",
           "|---|---|---|---|---|---|"]
    for (name, kind), members in sorted(families.items()):
        sizes = [s for s in SIZES if all(s in m["args"] for m in members)]
        if not sizes:
            continue
        centre = {s: Counter(m["args"][s] for m in members).most_common(1)[0][0] for s in sizes}
        label = members[0]["label"]
        for s in sizes:
            line = [m for m in members if all(m["args"][o] == centre[o] for o in sizes if o != s)]
            line = {m["args"][s]: m for m in line}
            if len(line) < 3:
                continue
            pts = []
            for v, m in sorted(line.items()):
                x = m["counters"].get(SIZE_COUNTER.get(s, ""), v)
                pts.append((x, m["cpu"]))
            others = ", ".join(f"{o} {centre[o]}" for o in sizes if o != s)
            varied = SIZE_COUNTER.get(s, s) if s in SIZE_COUNTER else s
            out.append(f"| {name} {label} | {varied} | {others} | {', '.join(f'{x:g}' for x, _ in pts)} | "
                       f"{', '.join(fmt(y) for _, y in pts)} | {slope(pts):.2f} |")
    out.append("")
    return out


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: peer_report.py RESULTS.json")
    context, runs = load(sys.argv[1])
    print(f"Run: {context.get('date', '?')}, {context.get('num_cpus', '?')} CPUs at {context.get('mhz_per_cpu', '?')} MHz, "
          f"load average {', '.join(f'{x:.2f}' for x in context.get('load_avg', []))}; "
          f"repetitions per figure: {max(len(r['cpu_us']) for r in runs)}.\n")
    print("\n".join(side_by_side(runs)))
    print("\n".join(growth(runs)))


if __name__ == "__main__":
    main()
