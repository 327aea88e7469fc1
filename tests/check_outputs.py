#!/usr/bin/env python3
"""Independent check of poltrack's exported statistics.

Usage: python3 tests/check_outputs.py RESULTS_DIR [RESULTS_DIR...]

Each RESULTS_DIR must hold trials.csv, summary.csv, comparison.csv,
recovery.csv, transient_recovery.csv and ert.csv (a folder missing one is refused). From the per-trial rows of
trials.csv alone this script recomputes, with NumPy/SciPy and no code shared
with the C++ (framework/report, framework/stats), what docs/design.md §7 and §11
("Moments and intervals", "Paired comparisons", "Recovery ECDF") promise:

  summary.csv     per (point, strategy): trials, oracle, strategy_name, the key
                  columns, rank_chord_mean (1 + number of strategies at the point
                  with a strictly smaller mean chord_mean; ties share a rank), and
                  for every metric and plugin property M: M_mean, M_sd (n - 1),
                  M_ci95_lo/hi (mean -/+ t_{0.975, n-1} sd / sqrt(n)) and M_n over
                  the finite values only (non-finite ones are left out). A property
                  that no trial of the row declares (empty cells) has empty cells.
                  A right-censored property C (manifest.json names its 0/1
                  indicator, "censored_by") has instead C_km_median, C_km_ci95_lo/hi
                  (the smallest exact value where the Kaplan-Meier curve S, S - 1.96
                  se and S + 1.96 se reach 1/2, se by Greenwood's formula; nan when
                  none does) and the counts C_events and C_censored.
                  The pooled_* percentiles come from the merged histograms in
                  results.sqlite, not from trials.csv, and are not checked.
  comparison.csv  per point, non-baseline strategy and metric: pairs (trials
                  where both values are finite, paired by trial index), the mean,
                  sd and Student-t interval of the differences strategy - baseline,
                  and the two-sided Wilcoxon signed-rank p-value (zeros dropped,
                  average ranks for ties; exact up to 50 non-zero pairs, ties
                  included; beyond, normal approximation with tie correction and a
                  continuity correction of 1/2). Every row must be present.
  recovery.csv    per (point, strategy, threshold): events = sum of
                  target_changes on every row; first row at 0 periods; periods
                  are bin ends of the documented binning (0..63 one per period,
                  then 16 integer-edged bins per octave); counts grow row by row;
                  the last row's recovered = events - sum of recover_<tag>_never;
                  the last row is the bin of the largest recover_<tag>_max; the
                  first recovered bin starts no later than the smallest per-trial
                  mean; and the total recovery time sum(recover_<tag>_mean x
                  recovered per trial) equals the histogram's total (exact when
                  every time is below 64 periods, otherwise within bin bounds).
  transient_recovery.csv  the same, with transients and transient_<tag>_*
                  (no _max metric: the last row's bin is not checked).
  ert.csv         per (point, strategy, event, threshold): events, recovered
                  and periods_spent as sums of the trials' counts and
                  *_spent metrics, ert = periods_spent / recovered (inf with no
                  recovery, nan with no event), an interval holding it, and its
                  ends within the Monte Carlo spread of NumPy's own percentile
                  bootstrap (2000 resamples of the trials): between its order
                  statistics at ranks q B +- (6 sqrt(B q (1 - q)) + 2); beyond
                  10 000 trials, the delta method's interval, recomputed.

Why: the byte-identity test only proves the outputs did not change; this proves
they are right, by a second implementation of the definitions.

Tolerances: relative 1e-9 (but at least 1e-14 of the data's magnitude, which
absorbs the rounding of a running Welford update), p-values relative 1e-6 or
absolute 1e-12; counts and labels exactly. Observed agreement on the committed
outputs: 2e-13 relative for values, 2e-14 for p-values. Each mismatch is
printed as "FILE:LINE column expected got"; the exit status is 1 on any
mismatch or missing file, 0 otherwise.
"""

import bisect
import csv
import json
import math
import os
import sys
from fractions import Fraction

try:
    import numpy as np
    from scipy import stats
except ImportError as e:  # pragma: no cover
    sys.exit(f"check_outputs.py needs NumPy and SciPy (Debian: python3-numpy python3-scipy): {e}")

FILES = ("trials.csv", "summary.csv", "comparison.csv", "recovery.csv", "transient_recovery.csv", "ert.csv")
# What each recovery ECDF counts: (trials.csv column of events, metric prefix, has a _max metric).
EVENTS = {"recovery.csv": ("target_changes", "recover_", True), "transient_recovery.csv": ("transients", "transient_", False)}
ERT_BOOTSTRAP_TRIALS = 10000  # beyond, the interval is the delta method's (framework/stats/ert.hpp)
ERT_EVENTS = {"target_change": ("target_changes", "recover_"), "transient": ("transients", "transient_")}
MOMENT_SUFFIXES = ("_mean", "_sd", "_ci95_lo", "_ci95_hi", "_n")
KM_SUFFIXES = ("_km_median", "_km_ci95_lo", "_km_ci95_hi", "_events", "_censored")
RTOL = 1e-9
P_RTOL, P_ATOL = 1e-6, 1e-12
# A value much smaller than the data it comes from (the sd of nearly constant
# values, a mean near 0) carries the data's rounding: its tolerance is at least
# RTOL x SCALE_FLOOR x max|data|, i.e. 1e-14 of the data's magnitude.
SCALE_FLOOR = 1e-5
EXACT_WILCOXON_MAX_N = 50  # design.md: exact p-value up to 50 non-zero pairs


# ---------------------------------------------------------------- reading


class Table:
    """A CSV file: its header and rows as dicts, each with its 1-based line number."""

    def __init__(self, path):
        self.name = os.path.basename(path)
        with open(path, newline="") as f:
            reader = csv.reader(f)
            self.header = next(reader)
            self.rows = []
            for line, cells in enumerate(reader, start=2):
                row = dict(zip(self.header, cells))
                row["__line__"] = line
                self.rows.append(row)


def number(cell):
    """A CSV number ('nan' and 'inf' included); None for an empty cell."""
    return None if cell == "" else float(cell)


def metric_and_property_names(summary_header):
    """Names with the five moment columns: metrics before the pooled_* columns, properties after."""
    names, pooled_seen = ([], []), False
    for column in summary_header:
        if column.startswith("pooled_"):
            pooled_seen = True
        if column.endswith("_mean"):
            base = column[: -len("_mean")]
            if all(base + s in summary_header for s in MOMENT_SUFFIXES):
                names[1 if pooled_seen else 0].append(base)
    return names


# ---------------------------------------------------------------- comparing


class Checker:
    """Counts checked values and collects mismatches as 'FILE:LINE column expected got'."""

    def __init__(self):
        self.checked = {}  # file name -> values checked
        self.mismatches = []

    def count(self, table, k=1):
        self.checked[table.name] = self.checked.get(table.name, 0) + k

    def fail(self, table, row, column, expected, got):
        line = row["__line__"] if row is not None else "-"
        self.mismatches.append(f"{table.name}:{line} {column} {expected!r} {got!r}")

    def text(self, table, row, column, expected):
        self.count(table)
        got = row.get(column)
        if got != expected:
            self.fail(table, row, column, expected, got)

    def integer(self, table, row, column, expected):
        self.count(table)
        got = row.get(column)
        try:
            ok = got is not None and got != "" and int(got) == expected
        except ValueError:
            ok = False
        if not ok:
            self.fail(table, row, column, expected, got)

    def real(self, table, row, column, expected, scale=0.0, rtol=RTOL, atol=0.0):
        """expected None means an empty cell; NaN matches NaN; else |got - expected| <= tolerance."""
        self.count(table)
        got_text = row.get(column)
        if not close(got_text, expected, scale, rtol, atol):
            self.fail(table, row, column, "" if expected is None else repr(expected), got_text)


def close(got_text, expected, scale, rtol, atol):
    if got_text is None:
        return False
    if expected is None:
        return got_text == ""
    try:
        got = float(got_text)
    except ValueError:
        return False
    if math.isnan(expected) or math.isnan(got):
        return math.isnan(expected) and math.isnan(got)
    if math.isinf(expected) or math.isinf(got):
        return expected == got
    return abs(got - expected) <= max(rtol * max(abs(expected), SCALE_FLOOR * scale), atol)


# ---------------------------------------------------------------- statistics


def t_quantile_975(df):
    """The 0.975 quantile of Student t, to full double precision.

    scipy.stats.t.ppf of SciPy < 1.17 (cdflib's cdft, Debian 12 ships 1.10) is
    off by up to ~4e-9 relative (df = 39: 2.0226909117 vs 2.0226909200; t.cdf
    of the former is 0.975 - 4.5e-10). Two Newton steps on t.sf, which is
    accurate, make it exact to rounding; without them the intervals would
    disagree with the (correct) Boost.Math quantile by up to 4e-10 of their scale.
    """
    q = stats.t.ppf(0.975, df)
    for _ in range(2):
        q += (stats.t.sf(q, df) - 0.025) / stats.t.pdf(q, df)
    return q


def moments(values):
    """(mean, sd, lo, hi, n, scale) of the finite values: sd with n - 1, Student-t 95% interval."""
    x = np.asarray([v for v in values if math.isfinite(v)], dtype=float)
    n = len(x)
    nan = float("nan")
    if n == 0:
        return nan, nan, nan, nan, 0, 0.0
    mean = math.fsum(x) / n
    scale = float(np.max(np.abs(x)))
    if n < 2:
        return mean, nan, nan, nan, n, scale
    sd = math.sqrt(math.fsum((x - mean) ** 2) / (n - 1))
    half = t_quantile_975(n - 1) * sd / math.sqrt(n)
    return mean, sd, mean - half, mean + half, n, max(scale, half)


def wilcoxon_p(differences):
    """Two-sided Wilcoxon signed-rank p-value as design.md documents it."""
    d = np.asarray([x for x in differences if x != 0.0], dtype=float)  # zeros dropped
    n = len(d)
    if n == 0:
        return 1.0
    ranks = stats.rankdata(np.abs(d))  # average ranks for ties
    tied = len(np.unique(np.abs(d))) < n
    if n <= EXACT_WILCOXON_MAX_N:
        if not tied:
            return float(stats.wilcoxon(d, zero_method="wilcox", method="exact").pvalue)
        # SciPy's exact mode assumes untied ranks (it truncates W+ and uses the
        # untied distribution), so with ties the permutation distribution is
        # built here, by tie group: a group of t ties at (doubled) rank r puts
        # k*r into W+ in C(t, k) of the 2^t sign patterns.
        return exact_tied_p(ranks, d > 0)
    return normal_p(d, ranks)


def exact_tied_p(ranks, positive):
    doubled = np.rint(2 * ranks).astype(int)
    distribution = [1]  # distribution[s] = sign patterns giving doubled W+ = s
    for r in np.unique(doubled):
        t = int(np.sum(doubled == r))
        group = [0] * (r * t + 1)
        for k in range(t + 1):
            group[k * r] = math.comb(t, k)
        distribution = list(np.convolve(np.array(distribution, dtype=object), np.array(group, dtype=object)))
    w2 = int(np.sum(doubled[positive]))
    total = 2 ** len(ranks)
    lower = Fraction(sum(distribution[: w2 + 1]), total)
    upper = Fraction(sum(distribution[w2:]), total)
    return float(min(Fraction(1), 2 * min(lower, upper)))


def normal_p(d, ranks):
    """Normal approximation, variance n(n+1)(2n+1)/24 - sum(t^3 - t)/48, continuity 1/2.

    SciPy's method="approx" with correction=True uses the same variance and
    z = (|W+ - mu| - 1/2) / sd, but when |W+ - mu| < 1/2 its z changes sign
    and p drops below 1. design.md says only "a continuity correction of 1/2";
    poltrack, like the textbook form, takes max(|W+ - mu| - 1/2, 0), so p = 1
    there. SciPy is used where the two agree, p = 1 elsewhere.
    """
    n = len(d)
    w_plus = float(np.sum(ranks[d > 0]))
    mu = n * (n + 1) / 4.0
    if abs(w_plus - mu) <= 0.5:
        return 1.0
    return float(stats.wilcoxon(d, zero_method="wilcox", correction=True, method="approx").pvalue)


# ---------------------------------------------------------------- recovery bins


def recovery_bin_edges():
    """First period of each timed bin, and 2^40 + 1 after the last: 0..63, then
    16 bins per octave from 64 to 2^40, edge k = ceil(2^(6 + k/16)) in exact integers."""
    edges = list(range(64))
    for k in range(16 * 34):
        power = 2 ** (96 + k)  # edge^16 >= 2^(96 + k)
        m = int(round(2 ** ((96 + k) / 16)))
        while m**16 < power:
            m += 1
        while (m - 1) ** 16 >= power:
            m -= 1
        edges.append(m)
    edges.append(2**40 + 1)
    return edges


EDGES = recovery_bin_edges()
BIN_END = {EDGES[b + 1] - 1: b for b in range(len(EDGES) - 1)}


def bin_of(periods):
    """The timed bin holding a recovery time."""
    return bisect.bisect_right(EDGES, periods) - 1


# ---------------------------------------------------------------- the checks


def group_trials(trials):
    """(point, strategy label) -> trial rows, in file order."""
    groups = {}
    for row in trials.rows:
        groups.setdefault((row["point"], row["strategy"]), []).append(row)
    return groups


def key_columns(trials):
    """variant, point and the sweep-axis columns (those before 'strategy')."""
    return trials.header[: trials.header.index("strategy")]


def check_summary(ck, trials, summary, groups, censored):
    metrics, properties = metric_and_property_names(summary.header)
    for name in metrics + properties:
        if name not in trials.header:
            ck.fail(summary, None, name, "a trials.csv column", "missing")
    keys = key_columns(trials)
    seen = set()
    chord_means = {}
    for (point, label), rows in groups.items():
        chord_means.setdefault(point, {})[label] = moments([number(r["chord_mean"]) for r in rows])[0]
    for row in summary.rows:
        key = (row["point"], row["strategy"])
        seen.add(key)
        rows = groups.get(key)
        if not rows:
            ck.fail(summary, row, "strategy", "a strategy with trials", key)
            continue
        for column in keys + ["strategy_name"]:
            ck.text(summary, row, column, rows[0][column])
        ck.integer(summary, row, "oracle", int(any(r["oracle"] == "1" for r in rows)))
        ck.integer(summary, row, "trials", len(rows))
        check_rank(ck, summary, row, chord_means[row["point"]], row["strategy"])
        for name in metrics:
            check_moments(ck, summary, row, name, [number(r.get(name, "")) for r in rows])
        for name, indicator in censored.items():
            declared = [(number(r[name]), r[indicator] == "1") for r in rows if r.get(name, "") != ""]
            check_kaplan_meier(ck, summary, row, name, declared)
        for name in properties:
            declared = [number(r[name]) for r in rows if r.get(name, "") != ""]
            if declared:
                check_moments(ck, summary, row, name, declared)
            else:
                for suffix in MOMENT_SUFFIXES:
                    ck.real(summary, row, name + suffix, None)
    for key in groups.keys() - seen:
        ck.fail(summary, None, "row", f"point {key[0]} strategy {key[1]}", "missing")


def check_rank(ck, summary, row, means, label):
    """1 + strategies with a strictly smaller mean; means equal to within rounding may go either way."""
    mine = means[label]
    tol = 1e-12 * abs(mine)
    below = sum(1 for m in means.values() if m < mine - tol)
    near = sum(1 for other, m in means.items() if other != label and abs(m - mine) <= tol)
    ck.count(summary)
    got = row["rank_chord_mean"]
    if not got.isdigit() or not (1 + below <= int(got) <= 1 + below + near):
        ck.fail(summary, row, "rank_chord_mean", 1 + below if near == 0 else f"{1 + below}..{1 + below + near}", got)


def kaplan_meier_median(pairs):
    """(median, ci95_lo, ci95_hi, events, censored) of right-censored (value, censored) pairs."""
    pairs = [(v, c) for v, c in pairs if v is not None and math.isfinite(v)]
    values = np.array([v for v, _ in pairs], dtype=float)
    exact = np.array([not c for _, c in pairs], dtype=bool)
    out = [math.nan, math.nan, math.nan]
    survival, greenwood = 1.0, 0.0
    for x in np.unique(values[exact]):
        at_risk = int(np.sum(values >= x))
        deaths = int(np.sum((values == x) & exact))
        survival *= 1.0 - deaths / at_risk
        if at_risk > deaths:
            greenwood += deaths / (at_risk * (at_risk - deaths))
        se = survival * math.sqrt(greenwood)
        for i, level in enumerate((survival, survival - 1.959963984540054 * se, survival + 1.959963984540054 * se)):
            if math.isnan(out[i]) and level <= 0.5 * (1 + 1e-12):  # 1/2 within rounding
                out[i] = x
    return out[0], out[1], out[2], int(exact.sum()), int((~exact).sum())


def check_kaplan_meier(ck, table, row, name, pairs):
    if not pairs:
        for suffix in KM_SUFFIXES:
            ck.real(table, row, name + suffix, None)
        return
    median, lo, hi, events, censored = kaplan_meier_median(pairs)
    for suffix, value in zip(KM_SUFFIXES[:3], (median, lo, hi)):
        ck.real(table, row, name + suffix, value, 0.0 if math.isnan(value) else abs(value))
    ck.integer(table, row, name + "_events", events)
    ck.integer(table, row, name + "_censored", censored)


def censored_properties(folder, summary):
    """{censored column: its indicator column}, from manifest.json's properties."""
    names = [c[: -len("_km_median")] for c in summary.header if c.endswith("_km_median")]
    if not names:
        return {}
    with open(os.path.join(folder, "manifest.json"), encoding="utf-8") as f:
        declared = json.load(f)["properties"]
    return {n: declared[n]["censored_by"] for n in names}


def check_moments(ck, table, row, name, values):
    mean, sd, lo, hi, n, scale = moments(values)
    ck.real(table, row, name + "_mean", mean, scale)
    ck.real(table, row, name + "_sd", sd, scale)
    ck.real(table, row, name + "_ci95_lo", lo, scale)
    ck.real(table, row, name + "_ci95_hi", hi, scale)
    ck.integer(table, row, name + "_n", n)


def check_comparison(ck, trials, summary, comparison, groups):
    metrics, _ = metric_and_property_names(summary.header)
    keys = key_columns(trials)
    labels_at = {}
    for point, label in groups:
        labels_at.setdefault(point, []).append(label)
    expected_rows = {}
    for row in comparison.rows:
        point, label, base, metric = row["point"], row["strategy"], row["baseline"], row["metric"]
        if (point, label, metric) in expected_rows:
            ck.fail(comparison, row, "row", "one row per point, strategy and metric", "duplicate")
        expected_rows[(point, label, metric)] = base
        if (point, label) not in groups or (point, base) not in groups or metric not in metrics:
            ck.fail(comparison, row, "strategy/baseline/metric", "known to trials.csv", f"{label}/{base}/{metric}")
            continue
        for column in keys:
            ck.text(comparison, row, column, groups[(point, label)][0][column])
        check_pairs(ck, comparison, row, groups[(point, label)], groups[(point, base)], metric)
    # Every strategy but the point's baseline must be compared on every metric.
    for point, labels in labels_at.items():
        bases = {b for (p, _, _), b in expected_rows.items() if p == point}
        if len(labels) > 1 and len(bases) != 1:
            ck.fail(comparison, None, "baseline", f"one baseline at point {point}", sorted(bases))
            continue
        for label in labels:
            if len(labels) > 1 and label not in bases:
                for metric in metrics:
                    ck.count(comparison)
                    if (point, label, metric) not in expected_rows:
                        ck.fail(comparison, None, "row", f"point {point} {label} {metric}", "missing")


def check_pairs(ck, table, row, strategy_rows, baseline_rows, metric):
    baseline = {r["trial"]: number(r[metric]) for r in baseline_rows}
    d = []
    for r in strategy_rows:
        x, y = number(r[metric]), baseline.get(r["trial"])
        if y is not None and x is not None and math.isfinite(x) and math.isfinite(y):
            d.append(x - y)  # strategy - baseline (design.md §11)
    mean, sd, lo, hi, n, scale = moments(d)
    ck.integer(table, row, "pairs", n)
    ck.real(table, row, "mean_diff", mean, scale)
    ck.real(table, row, "sd_diff", sd, scale)
    ck.real(table, row, "ci95_lo", lo, scale)
    ck.real(table, row, "ci95_hi", hi, scale)
    ck.real(table, row, "wilcoxon_p", wilcoxon_p(d), rtol=P_RTOL, atol=P_ATOL)


def check_recovery(ck, trials, recovery, groups):
    events_column, prefix, has_max = EVENTS[recovery.name]
    keys = key_columns(trials)
    curves = {}
    for row in recovery.rows:
        curves.setdefault((row["point"], row["strategy"], row["threshold"]), []).append(row)
    thresholds = sorted({t for (_, _, t) in curves})
    for (point, label), rows in groups.items():
        for threshold in thresholds:
            curve = curves.pop((point, label, threshold), None)
            ck.count(recovery)
            if curve is None:
                ck.fail(recovery, None, "row", f"point {point} {label} threshold {threshold}", "missing")
                continue
            tag = prefix + threshold.replace(".", "p")
            if tag + "_never" not in trials.header:
                ck.fail(recovery, curve[0], "threshold", f"columns {tag}_* in trials.csv", threshold)
                continue
            for column in keys + ["strategy_name"]:
                ck.text(recovery, curve[0], column, rows[0][column])
            ck.integer(recovery, curve[0], "oracle", int(any(r["oracle"] == "1" for r in rows)))
            check_curve(ck, recovery, curve, rows, tag, events_column, has_max)
    for point, label, threshold in curves:
        ck.fail(recovery, curves[(point, label, threshold)][0], "strategy", "a strategy with trials", label)


def check_curve(ck, table, curve, rows, tag, events_column, has_max):
    events = sum(int(number(r[events_column])) for r in rows)
    never = sum(int(number(r[tag + "_never"])) for r in rows)
    for row in curve:
        ck.integer(table, row, "events", events)
    if events == 0:  # one row, empty periods, zero counts
        ck.count(table)
        if len(curve) != 1:
            ck.fail(table, curve[1], "row", "a single row for no events", "another row")
        ck.real(table, curve[0], "periods", None)
        ck.integer(table, curve[0], "recovered", 0)
        return
    ck.integer(table, curve[0], "periods", 0)
    ck.integer(table, curve[-1], "recovered", events - never)
    periods = [int(r["periods"]) for r in curve]
    counts = [int(r["recovered"]) for r in curve]
    for i, row in enumerate(curve):
        ck.count(table)
        if periods[i] not in BIN_END:
            ck.fail(table, row, "periods", "the last period of a recovery bin", row["periods"])
        if i > 0:
            ck.count(table, 2)
            if periods[i] <= periods[i - 1]:
                ck.fail(table, row, "periods", f"> {periods[i - 1]}", row["periods"])
            if counts[i] <= counts[i - 1]:
                ck.fail(table, row, "recovered", f"> {counts[i - 1]}", row["recovered"])
    recovered = [(int(number(r[events_column])) - int(number(r[tag + "_never"])), r) for r in rows]
    recovered = [(k, r) for k, r in recovered if k > 0]
    if not recovered:
        return
    if has_max:
        check_extremes(ck, table, curve, periods, counts, recovered, tag)
    check_total_time(ck, table, curve, periods, counts, recovered, tag)


def check_extremes(ck, table, curve, periods, counts, recovered, tag):
    """The last row is the bin of the longest recovery; the first recovered bin starts at or below every mean."""
    longest = int(max(number(r[tag + "_max"]) for _, r in recovered))
    ck.integer(table, curve[-1], "periods", EDGES[bin_of(longest) + 1] - 1)
    first = next(i for i in range(len(counts)) if counts[i] > 0)
    smallest_mean = min(number(r[tag + "_mean"]) for _, r in recovered)
    ck.count(table)
    if EDGES[BIN_END.get(periods[first], 0)] > smallest_mean + 1e-9:
        ck.fail(table, curve[first], "periods", f"a bin starting <= {smallest_mean}", curve[first]["periods"])


def check_total_time(ck, table, curve, periods, counts, recovered, tag):
    """sum over trials of mean x recovered (integers) against the histogram's total."""
    total = 0
    for k, r in recovered:
        t = number(r[tag + "_mean"]) * k
        total += round(t)
        ck.count(table)
        if abs(t - round(t)) > 1e-6 * max(1.0, t):
            ck.fail(table, curve[-1], f"trials.csv:{r['__line__']} {tag}_mean x recovered", "an integer", t)
    low = high = 0
    previous = 0
    for p, c in zip(periods, counts):
        b = BIN_END.get(p, bin_of(p))
        low += EDGES[b] * (c - previous)
        high += p * (c - previous)
        previous = c
    ck.count(table)
    if not low <= total <= high:
        expected = low if low == high else f"{low}..{high}"
        ck.fail(table, curve[-1], f"recovered(total periods to recover, trials.csv {tag}_mean x count)", total, f"{expected} from the curve")


def check_percentile(ck, table, row, column, got, b, q):
    """got, a q-percentile of another 2000-resample bootstrap, must lie within the
    order statistics of NumPy's that the two estimates' Monte Carlo spread allows:
    ranks q B +- (6 sqrt(B q (1 - q)) + 2): 4 sd of a difference of two independent
    ranks, and two ranks more for the ties of a ratio of small counts."""
    n = len(b)
    k, dk = q * n, 6.0 * math.sqrt(n * q * (1 - q)) + 2
    band = b[max(0, math.floor(k - dk))], b[min(n - 1, math.ceil(k + dk))]
    ck.count(table)
    if not band[0] * (1 - 1e-12) <= got <= band[1] * (1 + 1e-12):
        ck.fail(table, row, column, f"{band[0]}..{band[1]} (NumPy bootstrap)", got)


def check_ert(ck, trials, ert, groups):
    """Sums, the ratio, and the bootstrap interval against NumPy's own resampling."""
    seen = set()
    rng = np.random.default_rng(20161216)
    for row in ert.rows:
        key = (row["point"], row["strategy"])
        rows = groups.get(key)
        ck.count(ert)
        if rows is None:
            ck.fail(ert, row, "strategy", "a strategy with trials", row["strategy"])
            continue
        if row["event"] not in ERT_EVENTS:
            ck.fail(ert, row, "event", "target_change or transient", row["event"])
            continue
        seen.add(key + (row["event"], row["threshold"]))
        events_column, prefix = ERT_EVENTS[row["event"]]
        tag = prefix + row["threshold"].replace(".", "p")
        ev = np.array([number(r[events_column]) for r in rows])
        rec = ev - np.array([number(r[tag + "_never"]) for r in rows])
        spent = np.array([number(r[tag + "_spent"]) for r in rows])
        ck.integer(ert, row, "events", int(ev.sum()))
        ck.integer(ert, row, "recovered", int(rec.sum()))
        ck.integer(ert, row, "periods_spent", int(spent.sum()))
        ratio = math.nan if ev.sum() == 0 else (spent.sum() / rec.sum() if rec.sum() > 0 else math.inf)
        ck.real(ert, row, "ert", ratio, ratio if math.isfinite(ratio) else 0.0)
        lo, hi = number(row["ert_ci95_lo"]), number(row["ert_ci95_hi"])
        ck.count(ert)
        if math.isfinite(ratio) and not (lo <= ratio <= hi):
            ck.fail(ert, row, "ert_ci95_lo..hi", f"an interval holding {ratio}", f"{lo}..{hi}")
        if math.isfinite(ratio) and len(rows) > ERT_BOOTSTRAP_TRIALS:
            # the delta method's interval for a ratio of means (framework/stats/ert.hpp)
            u = spent - ratio * rec
            h = 1.96 * math.sqrt(float((u * u).sum()) / ((len(rows) - 1) * len(rows))) / (rec.sum() / len(rows))
            ck.real(ert, row, "ert_ci95_lo", ratio - h, ratio)
            ck.real(ert, row, "ert_ci95_hi", ratio + h, ratio)
        elif math.isfinite(ratio) and math.isfinite(hi) and len(rows) > 1:
            idx = rng.integers(0, len(rows), size=(2000, len(rows)))
            r_sum = rec[idx].sum(axis=1)
            with np.errstate(divide="ignore", invalid="ignore"):
                b = np.where(r_sum > 0, spent[idx].sum(axis=1) / r_sum, np.inf)
            check_percentile(ck, ert, row, "ert_ci95_lo", lo, np.sort(b), 0.025)
            check_percentile(ck, ert, row, "ert_ci95_hi", hi, np.sort(b), 0.975)
    for point, label in groups:
        for event in ERT_EVENTS:
            ck.count(ert)
            if not any(k[:3] == (point, label, event) for k in seen):
                ck.fail(ert, None, "row", f"point {point} {label} {event}", "missing")


# ---------------------------------------------------------------- main


def check_folder(folder):
    """Returns ({file: values checked}, mismatch lines) for one results folder."""
    missing = [f for f in FILES if not os.path.isfile(os.path.join(folder, f))]
    if missing:
        return {}, [f"{folder}: missing {', '.join(missing)}"]
    trials, summary, comparison, recovery, transients, ert = (Table(os.path.join(folder, f)) for f in FILES)
    ck = Checker()
    groups = group_trials(trials)
    check_summary(ck, trials, summary, groups, censored_properties(folder, summary))
    check_comparison(ck, trials, summary, comparison, groups)
    check_recovery(ck, trials, recovery, groups)
    check_recovery(ck, trials, transients, groups)
    check_ert(ck, trials, ert, groups)
    return ck.checked, [os.path.join(folder, m) for m in ck.mismatches]


def main(argv):
    if len(argv) < 2:
        print(__doc__.splitlines()[2], file=sys.stderr)
        return 2
    failed = False
    for folder in argv[1:]:
        checked, mismatches = check_folder(folder)
        for line in mismatches:
            print(line)
        failed = failed or bool(mismatches)
        per_file = ", ".join(f"{name} {k}" for name, k in sorted(checked.items()))
        print(f"{folder}: {sum(checked.values())} values checked ({per_file}), {len(mismatches)} mismatches")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
