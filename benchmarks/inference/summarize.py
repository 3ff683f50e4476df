#!/usr/bin/env python3
"""Medians over the Cornell home scenes and the synthetic sizes from a bench_inference JSON file.

Usage: python3 benchmarks/inference/summarize.py out.json
(out.json from `bench_inference --benchmark_out=out.json --benchmark_out_format=json`).
Benchmark names end in the model whose weights scored the energies: Trained or Random.
"""
import json
import re
import statistics
import sys
from collections import defaultdict

ALGOS = ["boykov_kolmogorov", "push_relabel"]
UNIT_MS = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}


def main(path):
    data = json.load(open(path))
    for key, value in sorted(data.get("context", {}).items()):
        if key.startswith("weights_"):
            print("%s: %s" % (key, value))
    print("load average at start: %s" % data.get("context", {}).get("load_avg"))
    groups = defaultdict(list)
    synthetic = []
    for r in data["benchmarks"]:
        if r.get("run_type") == "aggregate":
            continue
        parts = r["name"].split("/iterations")[0].split("/")
        m = re.match(r"(BM_[A-Za-z]+?)(Trained|Random)$", parts[0])
        if not m:
            continue
        base, weights = m.groups()
        wall = r["real_time"] * UNIT_MS[r["time_unit"]]
        cpu = r["cpu_time"] * UNIT_MS[r["time_unit"]]
        if base == "BM_HomeQpbo":
            groups[("home qpbo", ALGOS[int(parts[1])], weights)].append(
                (wall, cpu, r.get("half_fraction", 0), r.get("build_fraction", 0),
                 r.get("fixed_fraction", 0)))
        elif base == "BM_HomeQpboPlain":
            groups[("home qpbo", "push_relabel plain", weights)].append(
                (wall, cpu, r.get("half_fraction", 0), r.get("build_fraction", 0),
                 r.get("fixed_fraction", 0)))
        elif base == "BM_HomeExact":
            groups[("home exact", "", weights)].append(
                (wall, cpu, r.get("bb_nodes", 0), r.get("optimal", 0)))
        elif base == "BM_SyntheticQpbo":
            synthetic.append(("qpbo " + ALGOS[int(parts[1])], weights, int(parts[2]), wall, cpu,
                              r.get("fixed_fraction", 0), r.get("half_fraction", 0)))
        elif base == "BM_SyntheticExact":
            synthetic.append(("exact", weights, int(parts[1]), wall, cpu, r.get("optimal", 0),
                              r.get("bb_nodes", 0)))
    for (what, algo, weights), rows in sorted(groups.items()):
        wall = statistics.median(x[0] for x in rows)
        cpu = statistics.median(x[1] for x in rows)
        worst = max(x[0] for x in rows)
        if what == "home qpbo":
            extra = "median half %.3f, fixed %.3f, build fraction %.2f" % (
                statistics.median(x[2] for x in rows), statistics.median(x[4] for x in rows),
                statistics.median(x[3] for x in rows))
        else:
            extra = "proved optimal %d/%d, root-closed %d" % (
                sum(x[3] for x in rows), len(rows), sum(1 for x in rows if x[2] == 1))
        print("%-10s %-18s %-7s scenes %2d  median %.2f ms wall (%.2f ms cpu), max %.1f ms wall; %s"
              % (what, algo, weights, len(rows), wall, cpu, worst, extra))
    for what, weights, n, wall, cpu, a, b in sorted(synthetic):
        if what == "exact":
            extra = "optimal %d, bb nodes %d" % (a, b)
        else:
            extra = "fixed %.3f, half %.3f" % (a, b)
        print("synthetic  %-22s %-7s N %4d  %.1f ms wall (%.1f ms cpu); %s"
              % (what, weights, n, wall, cpu, extra))


if __name__ == "__main__":
    main(sys.argv[1])
