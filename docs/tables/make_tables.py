#!/usr/bin/env python3
"""The tables of docs/results.md that come from results/science and results/breakdown.

Run from the repository's root after `poltrack run experiments/science.yaml` (and
breakdown.yaml); prints markdown to paste in place of the old tables. Every number is
read from the committed summary.csv files, so a table and its results cannot drift apart.
"""
import csv
import sys


def rows(experiment):
    with open(f"results/{experiment}/summary.csv", newline="") as f:
        return list(csv.DictReader(f))


def number(x):
    x = float(x)
    return f"{x:.3f}" if abs(x) >= 1 else f"{x:#.3g}"


def mean_cell(r):
    half = (float(r["time_chord_mean_ci95_hi"]) - float(r["time_chord_mean_ci95_lo"])) / 2
    frac = 100 * float(r["time_frac_chord_gt_0p1_mean"])
    return f"{number(r['time_chord_mean_mean'])} ± {half:.1g}, {frac:.1f}%"


def point_label(r):
    v = r["variant"]
    if v in ("scrambler", "fit"):
        label = f"scrambler {float(r['drift.rate']) / 1e3:g} krad/s"
        return label + (", own fit (K = 8)" if v == "fit" else "")
    if v == "random_walk":
        return f"random_walk {r['drift.linewidth']} Hz ({float(r['drift_rms_speed_mean']) / 1e3:.0f} krad/s rms)"
    return v


def science():
    by_point, strategies = {}, []
    for r in rows("science"):
        by_point.setdefault(int(r["point"]), []).append(r)
        name = r["strategy"].replace("[oracle]", "")
        if name not in strategies:
            strategies.append(name)
    out = ["| plant | " + " | ".join(f"`{s}`" for s in strategies) + " |",
           "|---" * (len(strategies) + 1) + "|"]
    for point in sorted(by_point):
        cells = by_point[point]
        honest = [c for c in cells if c["oracle"] != "1"]
        best = min(honest, key=lambda c: float(c["time_chord_mean_mean"]))
        text = [f"**{mean_cell(c)}**" if c is best else mean_cell(c) for c in cells]
        out.append(f"| {point_label(cells[0])} | " + " | ".join(text) + " |")
    return "\n".join(out)


def breakdown():
    def speed(r):
        k = lambda key: f"{float(r['drift_breakdown_speed_km_' + key]) / 1e3:.1f}"
        return f"{k('median')} [{k('ci95_lo')}, {k('ci95_hi')}]"
    by = {}
    for r in rows("breakdown"):
        by.setdefault(r["strategy"].replace("[oracle]", ""), []).append(r)
    out = ["| strategy | 1 krad/s → 1 Mrad/s (50 rad/s a period) | 1 krad/s → 2 Mrad/s (100 rad/s a period) | censored |",
           "|---|---|---|---|"]
    for name, (slow, fast) in by.items():
        censored = " / ".join(str(int(float(r["drift_breakdown_speed_censored"]))) for r in (slow, fast))
        out.append(f"| `{name}` | {speed(slow)} | {speed(fast)} | {censored} of {slow['trials']} |")
    return "\n".join(out)


if __name__ == "__main__":
    tables = {"science": science, "breakdown": breakdown}
    for name in sys.argv[1:] or tables:
        print(tables[name]() + "\n")
