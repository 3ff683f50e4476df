// Tests on the real Cornell data (../shared/data/cornell): the `evaluate` command's JSON, the
// max_class baseline against the paper's figure, and one home fold trained with context under a
// small iteration cap (Slow suites: they run in the release pass of CI only).
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "scenelab/eval/experiment.hpp"
#include "scenelab/io/cornell.hpp"

#include "support/run_cli.hpp"

namespace scenelab {
namespace {

const std::string kHome = "../shared/data/cornell/home";
const std::string kOffice = "../shared/data/cornell/office";

using scenelab::testing::run_cli;

TEST(CornellEvaluateCli, MaxClassJsonOnOffice) {
  int status = 0;
  const std::string out = run_cli("evaluate " + kOffice + " --variant max_class --json", &status);
  ASSERT_EQ(status, 0) << out;
  const auto j = nlohmann::json::parse(out);
  for (const char* key : {"micro_precision", "micro_recall", "macro_precision", "macro_recall",
                          "per_class", "confusion", "train_seconds", "inference"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["per_class"].size(), 17u);
  EXPECT_EQ(j["confusion"].size(), 17u);
  // One class predicted everywhere: macro precision = micro precision.
  EXPECT_NEAR(j["macro_precision"].get<double>(), j["micro_precision"].get<double>(), 0.011);
  EXPECT_GT(j["micro_precision"].get<double>(), 15.0);
  EXPECT_LT(j["micro_precision"].get<double>(), 40.0);
}

TEST(CornellEvaluateCli, RejectsBadArguments) {
  int status = 0;
  run_cli("evaluate " + kOffice + " --variant crf", &status);
  EXPECT_NE(status, 0);
  run_cli("evaluate /nonexistent/folder --variant node_only", &status);
  EXPECT_NE(status, 0);
  run_cli("evaluate " + kOffice + " --variant node_only --features colour", &status);
  EXPECT_NE(status, 0);
  for (const char* bad : {"--fold-threads 0", "--oracle crf", "--edge-scale -1", "--cache-size -1",
                          "--oracle-max-nodes -2", "--assoc-edge-columns 999", "--node-bins 0",
                          "--node-bins-grid 10 -1"}) {
    run_cli("evaluate " + kHome + " --variant parsimon --max-folds 1 --C 1 --passes 1 " + bad,
            &status);
    EXPECT_NE(status, 0) << bad;
  }
}

TEST(CornellHome, MaxClassMatchesThePaper) {
  const SegmentDataset ds = read_cornell(kHome);
  ExperimentParams p;
  p.variant = "max_class";
  const ExperimentReport r = run_experiment(ds, p);
  // Paper: 29.38 micro on home (fold-averaged); our fold average of the same rule.
  EXPECT_NEAR(r.metrics.micro_precision, 29.38, 0.5);
}

TEST(SlowCornellHome, OneFoldNodeOnlyAndParsimon) {
  const SegmentDataset ds = read_cornell(kHome);
  ExperimentParams p;
  p.variant = "node_only";
  p.C = 10.0;
  p.max_folds = 1;
  p.inference = "qpbo";
  p.train.epsilon = 0.01;
  const ExperimentReport node = run_experiment(ds, p);
  ASSERT_EQ(node.folds.size(), 1u);
  EXPECT_GT(node.metrics.micro_precision, 38.0);  // max_class on fold 1: 29.1
  p.variant = "parsimon";
  p.train.max_iterations = 12;
  // The 1-slack cutting plane capped at 12 iterations: with edge terms on the node scale
  // (the default since session 2) it has not started to use them by then, so this smoke test of
  // the cutting-plane path keeps session 1's nodes/edges scaling.
  p.edge_scale = 0.0;
  const ExperimentReport ctx = run_experiment(ds, p);
  ASSERT_EQ(ctx.folds.size(), 1u);
  EXPECT_EQ(ctx.folds[0].iterations, 12);
  EXPECT_GT(ctx.metrics.micro_precision, 29.1);
  EXPECT_EQ(ctx.folds[0].inference_ms.size(), ds.folds[0].test.size());
}

TEST(SlowCornellHome, OneFoldParsimonWithBcfwBeatsNodeOnly) {
  // The documented protocol (docs/learning.md) at a fixed C on fold 1: context must help.
  const SegmentDataset ds = read_cornell(kHome);
  ExperimentParams p;
  p.max_folds = 1;
  p.inference = "exact";
  p.mip_time_limit_seconds = 10.0;
  p.variant = "node_only";
  p.C = 30.0;
  const ExperimentReport node = run_experiment(ds, p);
  p.variant = "parsimon";
  p.trainer = "bcfw";
  p.passes = 40;
  p.assoc_edge_columns = 360;
  const ExperimentReport ctx = run_experiment(ds, p);
  ASSERT_EQ(ctx.folds.size(), 1u);
  EXPECT_GT(ctx.metrics.micro_precision, node.metrics.micro_precision + 3.0);
}

}  // namespace
}  // namespace scenelab
