#!/usr/bin/env bash
# Regenerates the paper's table on the real Cornell data (docs/results.md, section "Learning: the
# paper's table on the real Cornell data"): runs `scenelab evaluate --json` for every row, keeps
# the JSON under build/paper-table/, and writes the markdown next to the paper's numbers.
# Usage: bash scripts/paper-table.sh [--quick]   (after bash scripts/build.sh)
set -euo pipefail
cd "$(dirname "$0")/.."
cli=${SCENELAB_CLI:-build/bin/scenelab}
out=build/paper-table
mkdir -p "$out"
data=../shared/data/cornell
# Context models: block-coordinate Frank-Wolfe with cached corners, edge terms unscaled (the
# paper's Psi), the paper's associative/non-associative split of the edge features (first 36 raw
# features = 360 binned columns, docs/learning.md "Edge columns"), C by 3-fold CV inside each
# training fold (2 threads), one label per node by the exact solver at test time. Since session 4
# the context rows' inner CV tries C in {3, 10, 30, 100} (pooled inner accuracy), each inner
# split's C path warm-started from the previous C with 50 passes (docs/learning.md, "Model
# selection"). Every row chooses C by 3-fold CV inside each training fold.
edge_args=${EDGE_ARGS:-"--trainer bcfw --passes 100 --edge-scale 1 --assoc-edge-columns 360 --C-grid 3 10 30 100 --warm-path --path-passes 50 --selection-score pooled --inference exact --mip-time-limit 10"}
node_args=${NODE_ARGS:-"--C-grid 3 30 --epsilon 0.01 --max-iterations 300 --inference mip"}

run() {  # name, args...
  local name=$1
  shift
  if [[ -s "$out/$name.json" && -z "${FORCE:-}" ]]; then return; fi
  echo "== $name: $cli evaluate $*" >&2
  "$cli" evaluate "$@" --json > "$out/$name.json.tmp"
  mv "$out/$name.json.tmp" "$out/$name.json"
}

# Headline rows first (the whole run takes about 45 minutes on the 2-core machine).
# shellcheck disable=SC2086
run home-max_class "$data/home" --variant max_class --folds 4
# shellcheck disable=SC2086
run home-node_only-all "$data/home" --variant node_only --features all --folds 4 $node_args
for v in parsimon nonassoc assoc; do
  # shellcheck disable=SC2086
  run "home-$v" "$data/home" --variant "$v" --folds 4 $edge_args
done
for f in image shape; do
  # shellcheck disable=SC2086
  run "home-node_only-$f" "$data/home" --variant node_only --features "$f" --folds 4 $node_args
done
# Beyond the paper: node-only with the node binning (10 or 20 bins per feature) chosen by the
# inner CV together with C (docs/learning.md, "Node binning").
for kind in home office; do
  # shellcheck disable=SC2086
  run "$kind-node_only-all-bins" "$data/$kind" --variant node_only --features all --folds 4 $node_args --node-bins-grid 10 20
done
# Beyond the paper (session 4, s4-gbt): gradient-boosted trees on the raw node features (depth and
# rounds by inner CV on the training scenes), alone and stacked into parsimon (docs/learning.md,
# "Boosted-tree node model").
gbt_args=${GBT_ARGS:-"--node-model gbt"}
for kind in home office; do
  # shellcheck disable=SC2086
  run "$kind-node_only-gbt" "$data/$kind" --variant node_only --features all --folds 4 $gbt_args
done
# shellcheck disable=SC2086
run home-parsimon-stack-gbt "$data/home" --variant parsimon --folds 4 $edge_args --stack-gbt
# Beyond the paper (session 5, s5-stack): the context-aware boosted-tree node classifier (stacked
# context: a level-2 model on the neighbours' level-1 out-of-fold probabilities, split above /
# below by the vertical edge feature 37; docs/learning.md "Boosted-tree node model"). Home only:
# office has no edge features.
# shellcheck disable=SC2086
run home-node_only-stack-context "$data/home" --variant node_only --features all --folds 4 $gbt_args --stack-context --context-vertical-feature 37
run office-max_class "$data/office" --variant max_class --folds 4
for f in all image shape; do
  # shellcheck disable=SC2086
  run "office-node_only-$f" "$data/office" --variant node_only --features "$f" --folds 4 $node_args
done
attr_args=${ATTR_ARGS:-"--C-grid 1 10 100 --epsilon 0.01 --max-iterations 300 --inference qpbo"}
for kind in office home; do
  # shellcheck disable=SC2086
  run "$kind-attributes-node_only" "$data/$kind" --variant node_only --attributes $attr_args
done
attr_edge_args=${ATTR_EDGE_ARGS:-"--trainer bcfw --passes 100 --edge-scale 1 --assoc-edge-columns 360 --C-grid 3 30 --inference qpbo"}
# shellcheck disable=SC2086
run home-attributes-parsimon "$data/home" --variant parsimon --attributes $attr_edge_args

python3 - "$out" docs/results.md "$edge_args" "$node_args" <<'PY'
import json, os, sys
out, results, edge_args, node_args = sys.argv[1:5]
paper = {  # features, model: office micro, macroP, macroR, home micro, macroP, macroR
    "max_class": ("none", [26.33, 26.33, 5.88, 29.38, 29.38, 5.88]),
    "node_only-image": ("image", [46.67, 35.73, 31.67, 38.00, 15.03, 14.50]),
    "node_only-shape": ("shape", [75.36, 64.56, 60.88, 56.25, 35.90, 36.52]),
    "node_only-all": ("image+shape", [77.97, 69.44, 66.23, 56.50, 37.18, 34.73]),
    "assoc": ("image+shape+context", [75.94, 63.89, 61.79, 62.50, 44.65, 38.34]),
    "nonassoc": ("image+shape+context", [81.45, 76.79, 70.07, 72.38, 57.82, 53.62]),
    "parsimon": ("image+shape+context", [84.06, 80.52, 72.64, 73.38, 56.81, 54.80]),
}
def load(name):
    p = os.path.join(out, name + ".json")
    return json.load(open(p)) if os.path.exists(p) else None
def fmt(j, key):
    return "%.2f" % j[key] if j else "-"
lines = ["| features | model | office micro | office macroP | office macroR | home micro | home macroP | home macroR | home wall s | home inference |",
         "|---|---|---|---|---|---|---|---|---|---|"]
for row, (feats, nums) in paper.items():
    o, h = load("office-" + row), load("home-" + row)
    model = row.split("-")[0]
    ours = [fmt(o, k) for k in ("micro_precision", "macro_precision", "macro_recall")] + \
           [fmt(h, k) for k in ("micro_precision", "macro_precision", "macro_recall")]
    inf = "-"
    if h and model != "max_class":
        inf = "%s, median %.1f ms, max %.1f ms, QPBO-rounded micro %.2f" % (
            h["inference"]["method"], h["inference"]["median_ms"], h["inference"]["max_ms"],
            h["qpbo_rounded"]["micro_precision"])
    lines.append("| %s | %s (ours) | %s | %s | %s |" % (feats, model, " | ".join(ours),
                 "%.0f" % h.get("wall_seconds", h["train_seconds"]) if h else "-", inf))
    lines.append("| %s | %s (paper) | %s | | |" % (feats, model, " | ".join("%.2f" % v for v in nums)))
o, h = load("office-node_only-all-bins"), load("home-node_only-all-bins")
if o or h:
    ours = [fmt(o, k) for k in ("micro_precision", "macro_precision", "macro_recall")] + \
           [fmt(h, k) for k in ("micro_precision", "macro_precision", "macro_recall")]
    chosen = lambda j: "/".join(str(f["node_bins"][0]) if f.get("node_bins") else "10"
                                for f in j["fold_details"]) if j else "-"
    lines.append("| image+shape | node_only, 10 or 20 bins by inner CV (ours, beyond the paper) | %s | %.0f | bins per fold: office %s, home %s |" % (
        " | ".join(ours), h.get("wall_seconds", 0) if h else 0, chosen(o), chosen(h)))
o, h = load("office-node_only-gbt"), load("home-node_only-gbt")
if o or h:
    ours = [fmt(o, k) for k in ("micro_precision", "macro_precision", "macro_recall")] + \
           [fmt(h, k) for k in ("micro_precision", "macro_precision", "macro_recall")]
    chosen = lambda j: "/".join("%d x %d" % (f["boosted"]["depth"], f["boosted"]["rounds"])
                                for f in j["fold_details"]) if j else "-"
    lines.append("| image+shape | node_only, boosted trees `--node-model gbt` (ours, beyond the paper) | %s | %.0f | depth x rounds per fold: office %s, home %s |" % (
        " | ".join(ours), h.get("wall_seconds", 0) if h else 0, chosen(o), chosen(h)))
h = load("home-parsimon-stack-gbt")
if h:
    lines.append("| image+shape+context | parsimon + stacked boosted-tree scores `--stack-gbt` (ours, beyond the paper) | - | - | - | %s | %s | %s | %.0f | %s, median %.1f ms, max %.1f ms, QPBO-rounded micro %.2f |" % (
        fmt(h, "micro_precision"), fmt(h, "macro_precision"), fmt(h, "macro_recall"),
        h.get("wall_seconds", 0), h["inference"]["method"], h["inference"]["median_ms"],
        h["inference"]["max_ms"], h["qpbo_rounded"]["micro_precision"]))
h = load("home-node_only-stack-context")
if h:
    lines.append("| image+shape+context | node_only, stacked-context boosted trees `--node-model gbt --stack-context --context-vertical-feature 37` (ours, beyond the paper) | - | - | - | %s | %s | %s | %.0f | level 1 / level 2 depth x rounds per fold: %s |" % (
        fmt(h, "micro_precision"), fmt(h, "macro_precision"), fmt(h, "macro_recall"),
        h.get("wall_seconds", 0),
        "; ".join("%d x %d, %d x %d" % (f["boosted"]["depth"], f["boosted"]["rounds"],
                                        f["context"]["depth"], f["context"]["rounds"])
                  for f in h["fold_details"])))
section = ["## Learning: the paper's table on the real Cornell data", "",
           "Regenerate: `bash scripts/paper-table.sh` (JSON per row in build/paper-table/). 4 folds:",
           "home = the published folds, office = 4 contiguous groups of 6 scenes. Percent, averaged",
           "over folds (paper's definitions, docs/learning.md). Node binning fitted on each fold's",
           "training scenes; C by 3-fold CV inside each training fold (never the test scenes). Node-only",
           "rows: `%s` (one label per node by the per-node argmax, which is the" % node_args,
           "MIP optimum without edges). Context rows: `%s`." % edge_args,
           "\"home wall s\": wall seconds of the whole 4-fold run (C selection, training, test",
           "inference; folds on 2 threads), on the shared 2-core machine.", ""] + lines + [
           "", "Attributes (multi-label over the class attributes; node-only rows `--attributes %s`," % os.environ.get("ATTR_ARGS", "--C-grid 1 10 100 --epsilon 0.01 --max-iterations 300 --inference qpbo"),
           "the parsimon row `--attributes %s`; QPBO without the" % os.environ.get("ATTR_EDGE_ARGS", "--trainer bcfw --passes 100 --edge-scale 1 --assoc-edge-columns 360 --C-grid 3 30 --inference qpbo"),
           "one-label constraint; precision/recall over attribute indicators, fold-averaged; the",
           "paper's figures are for its full model):", "",
           "| data | model | micro P | micro R | macro P | macro R | paper P | paper R |",
           "|---|---|---|---|---|---|---|---|"] + [
           "| %s | node_only (ours) | %s | %s | %s | %s | %s | %s |" % ((kind, ) + tuple(
               fmt(load(kind + "-attributes-node_only"), k) for k in
               ("micro_precision", "micro_recall", "macro_precision", "macro_recall")) + pp)
           for kind, pp in (("office", ("87.92", "71.93")), ("home", ("83.12", "70.03")))] + [
           "| home | parsimon (ours) | %s | %s | %s | %s | 83.12 | 70.03 |" % tuple(
               fmt(load("home-attributes-parsimon"), k) for k in
               ("micro_precision", "micro_recall", "macro_precision", "macro_recall"))] + [
           "", "Assessment against the targets, ablations and what limits the figures: docs/learning.md,",
           "\"Results and targets\".", ""]
text = open(results).read()
start = text.index("## Learning: the paper's table on the real Cornell data")
end = text.find("\n## ", start + 1)
tail = text[end + 1:] if end >= 0 else ""
new = text[:start] + "\n".join(section) + ("\n" + tail if tail else "")
tmp = results + ".tmp"
open(tmp, "w").write(new)
os.replace(tmp, results)
print("\n".join(lines))
PY
