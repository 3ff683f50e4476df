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
    ablation = defaultdict(dict)  # (weights, switches) -> scene -> wall ms
    exact_scenes = defaultdict(dict)  # weights -> scene -> (wall, cpu, bb nodes)
    versus = defaultdict(list)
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
            exact_scenes[weights][int(parts[1])] = (wall, cpu, r.get("bb_nodes", 0))
        elif base == "BM_AblationExactHome":
            ablation[(weights, int(parts[3]))][int(parts[1])] = (wall, r.get("optimal", 0),
                                                                r.get("bb_nodes", 0))
        elif base == "BM_HomeMipVsExact":
            versus[weights].append((int(parts[1]), r.get("exact_ms", 0), r.get("paper_s", 0),
                                    r.get("paper_capped", 0), r.get("tight_s", 0),
                                    r.get("tight_optimal", 0), r.get("exact_optimal", 0),
                                    r.get("consistent", 0)))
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
                sum(x[3] for x in rows), len(rows), sum(1 for x in rows if x[2] <= 1))
        print("%-10s %-18s %-7s scenes %2d  median %.2f ms wall (%.2f ms cpu), max %.1f ms wall; %s"
              % (what, algo, weights, len(rows), wall, cpu, worst, extra))
    for weights, scenes in sorted(exact_scenes.items()):
        worst = sorted(scenes.items(), key=lambda kv: -kv[1][0])[:4]
        print("home exact %-7s slowest scenes: %s" % (weights, ", ".join(
            "%d: %.2f ms wall (%.2f cpu, %d bb nodes)" % (k, v[0], v[1], v[2]) for k, v in worst)))
    names = {0: "all on", 1: "no dead-end elimination", 2: "no component split",
             4: "no triplet clusters", 7: "all three off"}
    for (weights, switches), scenes in sorted(ablation.items()):
        walls = [v[0] for v in scenes.values()]
        print("ablation   %-7s %-24s scenes %2d  median %.2f ms, max %.1f ms wall, optimal %d, "
              "scene 2: %.1f ms (%d bb), scene 4: %.1f ms (%d bb)" % (
                  weights, names.get(switches, str(switches)), len(walls),
                  statistics.median(walls), max(walls), sum(v[1] for v in scenes.values()),
                  scenes.get(2, (0, 0, 0))[0], scenes.get(2, (0, 0, 0))[2],
                  scenes.get(4, (0, 0, 0))[0], scenes.get(4, (0, 0, 0))[2]))
    for weights, rows in sorted(versus.items()):
        for scene, exact_ms, paper_s, capped, tight_s, tight_opt, exact_opt, ok in sorted(rows):
            print("mip vs exact %-7s scene %2d: exact %.2f ms (optimal %d), paper %.2f s%s, "
                  "ratio %s%.1fx; tight %.2f s (optimal %d); consistent %d" % (
                      weights, scene, exact_ms, exact_opt, paper_s, " (capped)" if capped else "",
                      ">= " if capped else "", paper_s * 1e3 / exact_ms, tight_s, tight_opt, ok))
        ratios = [r[2] * 1e3 / r[1] for r in rows]
        print("mip vs exact %-7s scenes %d: paper capped %d, smallest ratio %.1fx, median %.0fx, "
              "exact max %.2f ms" % (weights, len(rows), sum(r[3] for r in rows), min(ratios),
                                      statistics.median(ratios), max(r[1] for r in rows)))
    for what, weights, n, wall, cpu, a, b in sorted(synthetic):
        if what == "exact":
            extra = "optimal %d, bb nodes %d" % (a, b)
        else:
            extra = "fixed %.3f, half %.3f" % (a, b)
        print("synthetic  %-22s %-7s N %4d  %.1f ms wall (%.1f ms cpu); %s"
              % (what, weights, n, wall, cpu, extra))


if __name__ == "__main__":
    main(sys.argv[1])
