#!/usr/bin/env python3
"""Recompute Table 1 of an experiment from its results.csv(.gz), independently
of the Rust report: per noise, method and metric, choose on draw 1 (pooled over
the scenes) among the settings that are neither the noisy input nor the
original method's output, break ties within the tolerance by the smaller
radius and then fewer points smoothed, and report the mean and sd over the
other draws.

    python3 scripts/table1.py docs/results/paper-640/results.csv.gz
"""
import csv, gzip, statistics as st, sys
from collections import defaultdict

path = sys.argv[1]
rows = list(csv.DictReader((gzip.open if path.endswith(".gz") else open)(path, "rt")))
scenes = sorted({r["scene"] for r in rows})
key = lambda r: (r["filter"], r["sigma_c"], r["method"], r["radius"], r["threshold"])
paper_filter = lambda noise: "gaussian" if noise.startswith("gaussian") else "bilateral"
metric_of = {"UQI": ("uqi", "uqi_noisy"), "UQI_w": ("uqi_windowed", "uqi_windowed_noisy")}

# The original's scores per (scene, draw, noise, filter, radius): what "equal to the original" means.
original = {(r["scene"], r["seed"], r["noise"], r["filter"], r["sigma_c"], r["radius"]): (r["uqi"], r["uqi_windowed"])
            for r in rows if r["method"] == "original"}

def degenerate(r):
    if float(r["fraction_smoothed"]) == 0 or (r["uqi"], r["uqi_windowed"]) == (r["uqi_noisy"], r["uqi_windowed_noisy"]):
        return True
    o = original.get((r["scene"], r["seed"], r["noise"], r["filter"], r["sigma_c"], r["radius"]))
    return r["method"] != "original" and o == (r["uqi"], r["uqi_windowed"])

def tolerance(noise, metric):
    """The sd over the reported draws of the original's difference between neighbouring radii (median)."""
    col = metric_of[metric][0]
    by = defaultdict(lambda: defaultdict(list))  # (filter, radius) -> draw -> scores
    for r in rows:
        if r["noise"] == noise and r["method"] == "original" and r["sigma_c"] == "5" and r["seed"] != "1" and r[col]:
            by[(r["filter"], float(r["radius"]))][r["seed"]].append(float(r[col]))
    sds = []
    for f in {f for f, _ in by}:
        radii = sorted(rad for g, rad in by if g == f)
        for a, b in zip(radii, radii[1:]):
            draws = [d for d in by[(f, a)] if d in by[(f, b)] and len(by[(f, a)][d]) == len(by[(f, b)][d]) == len(scenes)]
            diffs = [st.mean(by[(f, b)][d]) - st.mean(by[(f, a)][d]) for d in draws]
            if len(diffs) >= 2:
                sds.append(st.stdev(diffs))
    return st.median(sds) if sds else 0.0

for noise in sorted({r["noise"] for r in rows}):
    for metric, (col, _) in metric_of.items():
        tol = tolerance(noise, metric)
        for method in ["original", "discrimination", "variation", "batch"]:
            pool = defaultdict(list)
            for r in rows:
                if (r["seed"] == "1" and r["noise"] == noise and r["method"] == method and r["sigma_c"] == "5"
                        and r["filter"] == paper_filter(noise) and r[col]):
                    pool[key(r)].append(r)
            scored = [(st.mean(float(r[col]) for r in v), k, v) for k, v in pool.items()
                      if len(v) == len(scenes) and not all(degenerate(r) for r in v)]
            if not scored:
                continue
            top = max(s for s, _, _ in scored)
            tied = [x for x in scored if x[0] >= top - tol]
            score, k, v = min(tied, key=lambda x: (float(x[1][3]), st.mean(float(r["fraction_smoothed"]) for r in x[2]), -x[0]))
            per_draw = defaultdict(list)
            for r in rows:
                if r["noise"] == noise and key(r) == k and r["seed"] != "1" and r[col]:
                    per_draw[r["seed"]].append(float(r[col]))
            means = [st.mean(v) for v in per_draw.values() if len(v) == len(scenes)]
            report = f"{st.mean(means):.4f} ± {st.stdev(means):.4f} over {len(means)} draws" if len(means) > 1 else "–"
            t = f", t = {k[4]}" if k[4] else ""
            print(f"{noise} | {method} | by {metric} | {k[0]}, r = {k[3]}{t} | {report} | ties {len(tied) - 1}")
