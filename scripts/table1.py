#!/usr/bin/env python3
"""Recompute Table 1 of an experiment from its CSVs, independently of the Rust
report, by the rule docs/results.md states once:

- per noise, method and metric, the settings of the paper's filter at σc = 5
  are scored on draw 1 (the mean over the scenes) and the ones whose output
  is the noisy input or the original method's are left out (t = 0 always:
  no entropy is below it, so discrimination smooths nothing and variation
  and batch are the original at R/20);
- the settings within the tolerance of the best are the tie set (the
  tolerance: over the other draws, the sd of the original method's change
  between neighbouring radii, the median over the paper's filters and radii,
  never below 0.0001, the tables' precision);
- a tie set timed in tie-timings.csv (beside results.csv) goes to the fastest
  median time; the settings within the timing floor of it (the largest ratio
  between the reference's medians first and last in the rounds) stay tied,
  and the best score of them is chosen, then the smaller radius, then the
  lower threshold; a tie set not timed goes to the best score, then the
  smaller radius, then the lower threshold;
- the chosen setting is reported as the mean and sd over the other draws,
  with the size of its tie set and how the tie was decided (the fastest
  median, the settings within the floor of it, the chosen one's median).

    python3 scripts/table1.py docs/results/paper-640/results.csv.gz

The arithmetic follows the lab's (sums in file order, the same median), so
the two pick the same settings to the bit; a lab test checks it.
"""
import csv, gzip, math, os, sys
from collections import defaultdict

PAPER_FILTERS = ("mean", "gaussian", "bilateral")


def read(path):
    with (gzip.open if path.endswith(".gz") else open)(path, "rt") as f:
        return list(csv.DictReader(f))


def mean(v):
    return sum(v) / len(v)


def sd(v):
    m = mean(v)
    return math.sqrt(sum((x - m) ** 2 for x in v) / (len(v) - 1)) if len(v) > 1 else 0.0


def median(v):
    v = sorted(v)
    at = 0.5 * (len(v) - 1)
    lo, hi = math.floor(at), math.ceil(at)
    return v[lo] + (v[hi] - v[lo]) * (at - lo)


path = sys.argv[1]
rows = read(path)
folder = os.path.dirname(path)
ties_path = os.path.join(folder, "tie-timings.csv")
tie_runs = read(ties_path) if os.path.exists(ties_path) else []
scenes = sorted({r["scene"] for r in rows})
key = lambda r: (r["filter"], r["sigma_c"], r["method"], r["radius"], r["threshold"])
paper_filter = lambda noise: "gaussian" if noise.startswith("gaussian") else "bilateral"
metric_of = {"UQI": ("uqi", "uqi_noisy"), "UQI_w": ("uqi_windowed", "uqi_windowed_noisy")}

# The original's scores per (scene, draw, noise, filter, σc, radius): what "equal to the original" means.
original = {(r["scene"], r["seed"], r["noise"], r["filter"], r["sigma_c"], r["radius"]): (r["uqi"], r["uqi_windowed"])
            for r in rows if r["method"] == "original"}

# Tie timings: each member's median, and the timing floor.
member_times, reference = defaultdict(list), defaultdict(list)
for t in tie_runs:
    k = (t["noise"],) + key(t)
    (member_times if t["role"] == "member" else reference)[(k, t["role"])].append(float(t["time_ms"]))
medians = {k: median(v) for (k, _), v in member_times.items()}
floor = 1.0
for (k, role), first in reference.items():
    last = reference.get((k, "reference-last"))
    if role == "reference-first" and last:
        a, b = median(first), median(last)
        floor = max(floor, a / b, b / a)


def degenerate(r):
    if float(r["fraction_smoothed"]) == 0 or (r["uqi"], r["uqi_windowed"]) == (r["uqi_noisy"], r["uqi_windowed_noisy"]):
        return True
    if r["threshold"] and float(r["threshold"]) == 0:
        return True  # no entropy below 0: the input (discrimination) or the original at R/20
    o = original.get((r["scene"], r["seed"], r["noise"], r["filter"], r["sigma_c"], r["radius"]))
    return r["method"] != "original" and o == (r["uqi"], r["uqi_windowed"])


def tolerance(noise, metric):
    """The sd over the reported draws of the original's difference between neighbouring radii (median)."""
    col = metric_of[metric][0]
    by = defaultdict(lambda: defaultdict(list))  # (filter, radius) -> draw -> scores
    for r in rows:
        if (r["noise"] == noise and r["method"] == "original" and r["filter"] in PAPER_FILTERS
                and r["sigma_c"] == "5" and r["seed"] != "1" and r[col]):
            by[(r["filter"], float(r["radius"]))][r["seed"]].append(float(r[col]))
    sds = []
    for f in sorted({f for f, _ in by}):
        radii = sorted(rad for g, rad in by if g == f)
        for a, b in zip(radii, radii[1:]):
            draws = [d for d in sorted(by[(f, a)], key=int)
                     if d in by[(f, b)] and len(by[(f, a)][d]) == len(by[(f, b)][d]) == len(scenes)]
            diffs = [mean(by[(f, b)][d]) - mean(by[(f, a)][d]) for d in draws]
            if len(diffs) >= 2:
                sds.append(sd(diffs))
    return max(median(sds) if sds else 0.0, 1e-4)  # never below the tables' precision


def by_score(x):
    score, k = x[0], x[1]
    return (-score, float(k[3]), float(k[4] or 0))


def choose(noise, tied):
    """The rule: the fastest, then the best score within the floor; untimed, the best score.
    Returns the choice and how it was decided, for the table."""
    times = [medians.get((noise,) + k) for _, k in tied]
    if len(tied) < 2:
        return tied[0], "no tie"
    if not all(t is not None for t in times):
        return min(tied, key=by_score), "not timed: the best score"
    fastest = min(times)
    near = [x for x, t in zip(tied, times) if t <= fastest * floor]
    chosen = min(near, key=by_score)
    return chosen, (f"fastest {fastest:.0f} ms; {len(near)} within ×{floor:.2f} of it; "
                    f"chosen {medians[(noise,) + chosen[1]]:.0f} ms")


for noise in sorted({r["noise"] for r in rows}):
    for metric, (col, _) in metric_of.items():
        tol = tolerance(noise, metric)
        for method in ["original", "discrimination", "variation", "batch"]:
            pool = defaultdict(list)
            for r in rows:
                if (r["seed"] == "1" and r["noise"] == noise and r["method"] == method and r["sigma_c"] == "5"
                        and r["filter"] == paper_filter(noise) and r[col]):
                    pool[key(r)].append(r)
            scored = [(mean([float(r[col]) for r in v]), k) for k, v in pool.items()
                      if len(v) == len(scenes) and not all(degenerate(r) for r in v)]
            if not scored:
                continue
            top = max(s for s, _ in scored)
            tied = [x for x in scored if x[0] >= top - tol]
            (score, k), decided = choose(noise, tied)
            per_draw = defaultdict(list)
            for r in rows:
                if r["noise"] == noise and key(r) == k and r["seed"] != "1" and r[col]:
                    per_draw[r["seed"]].append(float(r[col]))
            means = [mean(v) for v in per_draw.values() if len(v) == len(scenes)]
            report = f"{mean(means):.4f} ± {sd(means):.4f} over {len(means)} draws" if len(means) > 1 else "–"
            t = f", t = {k[4]}" if k[4] else ""
            print(f"{noise} | {method} | by {metric} | {k[0]}, r = {k[3]}{t} | {report} | ties {len(tied) - 1} | {decided}")
