#!/usr/bin/env python3
"""Plot the CSV of tools/measure/sparse_markers.sh as an SVG (docs/figures/sparse-markers.svg):
pose error p90 and frame error median against the number of user markers, one line per
tables kind (personal solid, pooled dashed), motion (kick blue, throw orange) and person.
Usage: tools/measure/sparse_markers_plot.py sparse.csv docs/figures/sparse-markers.svg
Standard library only; the style follows kata's own plots (tools/eval/svg.cpp)."""
import csv
import sys

INK, GRID = "#282828", "#d2d2d2"
COLOURS = {"kick": "#1f77b4", "throw": "#ff7f0e"}
MARKERS = [31, 12, 8, 6, 5]
WIDTH, PANEL_H, LEFT, RIGHT, TOP = 820, 250, 70, 240, 40


def nice_step(top):
    """A round tick step (1, 2 or 5 times a power of ten) giving about five ticks."""
    raw = top / 5
    power = 10 ** len(str(int(raw))) / 10 if raw >= 1 else 1
    for m in (1, 2, 5, 10):
        if m * power >= raw:
            return m * power
    return 10 * power


def main(source, target):
    rows = [r for r in csv.DictReader(open(source)) if r["frame_median"] not in ("", "refused")]
    series = {}
    for r in rows:
        series.setdefault((r["tables"], r["motion"], r["person"]), {})[int(r["markers"])] = r
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{WIDTH}" height="{TOP + 2 * (PANEL_H + 50)}" '
           f'font-family="DejaVu Sans, sans-serif" font-size="12" fill="{INK}">',
           f'<rect width="100%" height="100%" fill="white"/>',
           f'<text x="{WIDTH / 2}" y="22" text-anchor="middle" font-size="14">Fewer user markers: HDM05, actor bd 001, '
           f'whole takes against the independent truth</text>']
    plot_w = WIDTH - LEFT - RIGHT

    def x_px(m):
        return LEFT + plot_w * MARKERS.index(m) / (len(MARKERS) - 1)

    for k, (key, label, top_value) in enumerate([("pose_p90_mm", "pose error p90 (mm)", None),
                                                   ("frame_median", "frame error median (frames)", None)]):
        top = TOP + k * (PANEL_H + 50)
        values = [float(r[key]) for r in rows]
        step = nice_step(max(values) if values else 1)
        ticks = int(max(values) // step) + 1 if values else 1
        y_max = step * ticks

        def y_px(v):
            return top + PANEL_H - PANEL_H * v / y_max

        for i in range(ticks + 1):
            v = step * i
            out.append(f'<line x1="{LEFT}" x2="{LEFT + plot_w}" y1="{y_px(v):.1f}" y2="{y_px(v):.1f}" stroke="{GRID}"/>')
            out.append(f'<text x="{LEFT - 6}" y="{y_px(v) + 4:.1f}" text-anchor="end">{v:.0f}</text>')
        for m in MARKERS:
            out.append(f'<text x="{x_px(m):.1f}" y="{top + PANEL_H + 16}" text-anchor="middle">{m}</text>')
        out.append(f'<text x="{LEFT + plot_w / 2}" y="{top + PANEL_H + 34}" text-anchor="middle">user markers '
                   f'(31 = the full skeleton set; 6 = head, hands, waist, feet; 5 = no waist)</text>')
        out.append(f'<text transform="translate(16,{top + PANEL_H / 2}) rotate(-90)" text-anchor="middle">{label}</text>')
        for (tables, motion, person), by_markers in sorted(series.items()):
            points = [(x_px(m), y_px(float(by_markers[m][key]))) for m in MARKERS if m in by_markers]
            dash = '' if tables == "personal" else ' stroke-dasharray="6,4"'
            out.append(f'<polyline fill="none" stroke="{COLOURS[motion]}" stroke-width="{2 if person == "dg" else 1.2}"'
                       f'{dash} points="{" ".join(f"{x:.1f},{y:.1f}" for x, y in points)}"/>')
    legend_y = TOP + 10
    for i, (tables, motion, person) in enumerate(sorted(series)):
        y = legend_y + 18 * i
        dash = '' if tables == "personal" else ' stroke-dasharray="6,4"'
        out.append(f'<line x1="{WIDTH - RIGHT + 14}" x2="{WIDTH - RIGHT + 44}" y1="{y}" y2="{y}" stroke="{COLOURS[motion]}"'
                   f' stroke-width="{2 if person == "dg" else 1.2}"{dash}/>')
        name = f"{motion} {person}" if tables == "personal" else f"{motion}, {person} left out"
        out.append(f'<text x="{WIDTH - RIGHT + 50}" y="{y + 4}">{tables} {name}</text>')
    out.append(f'<text x="{WIDTH - RIGHT + 14}" y="{legend_y + 18 * len(series) + 10}" font-size="11">'
               f'a missing point: training refused</text>')
    out.append('</svg>')
    open(target, "w").write("\n".join(out) + "\n")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
