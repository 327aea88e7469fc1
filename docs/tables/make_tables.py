#!/usr/bin/env python3
"""The tables of docs/results.md that come from results/science and results/breakdown.

Run from the repository's root after `poltrack run experiments/science.yaml` (and
breakdown.yaml); prints markdown to paste in place of the old tables. Every number is
read from the committed summary.csv files, so a table and its results cannot drift apart.
"""
import csv
import sys


def rows_of(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def rows(experiment):
    return rows_of(f"results/{experiment}/summary.csv")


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


# The science variants that put the loop's flaws on the scrambler at 100 krad/s.
FLAWS = ["latency1", "latency3", "tau0p3", "tau1", "latency3_tau1", "window", "noise1"]
FLAW_LABELS = {"latency1": "polarimeter latency 1 period", "latency3": "polarimeter latency 3 periods",
               "tau0p3": "device tau 0.3 us", "tau1": "device tau 1 us",
               "latency3_tau1": "latency 3 periods and tau 1 us", "window": "integrating polarimeter, window 1 period",
               "noise1": "1 deg polarimeter noise"}


def strategy_name(r):
    return r["strategy"].replace("[oracle]", "")


def table(points, label, strategies):
    """One row per point (a list of summary rows), a column per strategy ("-" if absent)."""
    out = ["| | " + " | ".join(f"`{s}`" for s in strategies) + " |", "|---" * (len(strategies) + 1) + "|"]
    for cells in points:
        by = {strategy_name(c): c for c in cells}
        honest = [c for c in cells if c["oracle"] != "1"]
        best = min(honest, key=lambda c: float(c["time_chord_mean_mean"]))
        text = []
        for s in strategies:
            c = by.get(s)
            text.append("-" if c is None else f"**{mean_cell(c)}**" if c is best else mean_cell(c))
        out.append(f"| {label(cells[0])} | " + " | ".join(text) + " |")
    return "\n".join(out)


def by_point(experiment, keep):
    points, strategies = {}, []
    for r in rows(experiment):
        if not keep(r):
            continue
        points.setdefault(int(r["point"]), []).append(r)
        if strategy_name(r) not in strategies:
            strategies.append(strategy_name(r))
    return [points[p] for p in sorted(points)], strategies


def science():
    points, strategies = by_point("science", lambda r: r["variant"] not in FLAWS)
    return table(points, point_label, strategies).replace("| |", "| plant |", 1)


def flaws():
    points, strategies = by_point("science", lambda r: r["variant"] in FLAWS)
    points.sort(key=lambda cells: FLAWS.index(cells[0]["variant"]))
    return table(points, lambda r: FLAW_LABELS[r["variant"]], strategies).replace("| |", "| the loop |", 1)


def loop_period():
    out = []
    for rate in ("100000", "1000000"):
        points, strategies = by_point("loop_period", lambda r: r["drift.rate"] == rate)
        label = lambda r: f"T = {float(r['period']) * 1e6:g} us (rT = {float(r['period']) * float(rate):g} rad)"
        out.append(f"Scrambler at {float(rate) / 1e3:g} krad/s:\n\n" + table(points, label, strategies))
    return "\n\n".join(out)


def ert():
    """COCO's expected running time after the reference scenario's target changes and
    lightning's transients, with its 95% bootstrap interval."""
    cells, strategies = {}, []
    for r in rows_of("results/science/ert.csv"):
        name = strategy_name(r)
        if r["variant"] in FLAWS or r["variant"] == "fit":
            continue
        if name not in strategies:
            strategies.append(name)
        cells[(r["variant"], r["event"], r["threshold"], name)] = r
    g = lambda x: f"{float(x):.3g}"
    out = ["| | " + " | ".join(f"`{s}`" for s in strategies) + " |", "|---" * (len(strategies) + 1) + "|"]
    for variant, event, what in (("reference", "target_change", "a target change"),
                                 ("lightning", "transient", "a transient")):
        for threshold in ("0.1", "0.01"):
            text = [f"{g(c['ert'])} [{g(c['ert_ci95_lo'])}, {g(c['ert_ci95_hi'])}]"
                    for c in (cells[(variant, event, threshold, s)] for s in strategies)]
            out.append(f"| ERT to chord < {threshold} after {what}, `{variant}` (periods) | " + " | ".join(text) + " |")
    return "\n".join(out)


def plants():
    """Every plant: the time-averaged chord (rank at the plant) of each strategy."""
    points, strategies = by_point("plants", lambda r: True)
    out = ["| plant | drift rms / max speed (krad/s) | " + " | ".join(f"`{s}`" for s in strategies) + " |",
           "|---" * (len(strategies) + 2) + "|"]
    for cells in points:
        ranked = sorted(cells, key=lambda c: float(c["time_chord_mean_mean"]))
        by = {strategy_name(c): c for c in cells}
        first = cells[0]
        speeds = f"{float(first['drift_rms_speed_mean']) / 1e3:.3g} / {float(first['drift_max_speed_mean']) / 1e3:.3g}"
        text = []
        for s in strategies:
            c = by[s]
            half = (float(c["time_chord_mean_ci95_hi"]) - float(c["time_chord_mean_ci95_lo"])) / 2
            text.append(f"{float(c['time_chord_mean_mean']):.4f} ± {half:.2g} ({ranked.index(c) + 1})")
        out.append(f"| `{first['variant']}` | {speeds} | " + " | ".join(text) + " |")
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
    tables = {"science": science, "flaws": flaws, "ert": ert, "plants": plants, "breakdown": breakdown,
              "loop_period": loop_period}
    for name in sys.argv[1:] or tables:
        print(tables[name]() + "\n")
