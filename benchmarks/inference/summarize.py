#!/usr/bin/env python3
"""Medians over the Cornell home scenes and the synthetic sizes from a bench_inference JSON file.

Usage: python3 benchmarks/inference/summarize.py out.json
(out.json from `bench_inference --benchmark_out=out.json --benchmark_out_format=json`).
"""
import json
import statistics
import sys
from collections import defaultdict


def main(path):
    runs = json.load(open(path))["benchmarks"]
    groups = defaultdict(list)
    for r in runs:
        if r.get("run_type") == "aggregate":
            continue
        name = r["name"].split("/iterations")[0]
        parts = name.split("/")
        ms_wall = r["real_time"] * {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[r["time_unit"]]
        ms_cpu = r["cpu_time"] * {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[r["time_unit"]]
        if parts[0] == "BM_HomeQpbo":
            algo = ["boykov_kolmogorov", "push_relabel"][int(parts[1])]
            groups[("home qpbo", algo)].append((ms_wall, ms_cpu, r.get("half_fraction", 0),
                                                r.get("build_fraction", 0)))
        elif parts[0] == "BM_HomeExact":
            groups[("home exact", "")].append((ms_wall, ms_cpu, r.get("bb_nodes", 0),
                                               r.get("optimal", 0)))
    for (what, algo), rows in sorted(groups.items()):
        wall = statistics.median(x[0] for x in rows)
        cpu = statistics.median(x[1] for x in rows)
        worst = max(x[0] for x in rows)
        extra = ""
        if what == "home qpbo":
            extra = "median half fraction %.3f, median build fraction %.2f" % (
                statistics.median(x[2] for x in rows), statistics.median(x[3] for x in rows))
        else:
            extra = "proved optimal %d/%d, root-closed %d" % (
                sum(x[3] for x in rows), len(rows), sum(1 for x in rows if x[2] == 1))
        print("%-11s %-18s scenes %2d  median %.2f ms wall (%.2f ms cpu), max %.1f ms wall; %s" %
              (what, algo, len(rows), wall, cpu, worst, extra))


if __name__ == "__main__":
    main(sys.argv[1])
