// Tests of evaluation: the paper's precision/recall definitions on hand-made predictions, fold
// averaging, the max_class baseline, and that no test scene influences training (binning
// thresholds, chosen C, weights) in the k-fold runner.
#include <gtest/gtest.h>

#include "scenelab/core/error.hpp"
#include "scenelab/eval/experiment.hpp"
#include "scenelab/eval/metrics.hpp"
#include "support/synthetic_scenes.hpp"

namespace scenelab {
namespace {

TEST(Metrics, PaperDefinitions) {
  // truth: 0 0 0 1 1 2 ; prediction: 0 0 1 1 0 0
  const Metrics m = compute_metrics({0, 0, 0, 1, 1, 2}, {0, 0, 1, 1, 0, 0}, 3);
  EXPECT_NEAR(m.micro_precision, 100.0 * 3 / 6, 1e-12);
  EXPECT_NEAR(m.micro_recall, 100.0 * 3 / 6, 1e-12);
  // class 0: predicted 4, correct 2 -> P 50, R 66.7; class 1: predicted 2, correct 1 -> P 50,
  // R 50; class 2: never predicted (P undefined, skipped), R 0.
  EXPECT_NEAR(m.per_class[0].precision, 50.0, 1e-12);
  EXPECT_NEAR(m.per_class[0].recall, 200.0 / 3, 1e-12);
  EXPECT_NEAR(m.macro_precision, 50.0, 1e-12);
  EXPECT_NEAR(m.macro_recall, (200.0 / 3 + 50.0 + 0.0) / 3, 1e-12);
  EXPECT_EQ(m.confusion(2, 0), 1);
  EXPECT_EQ(m.confusion(0, 1), 1);
  EXPECT_EQ(m.confusion.sum(), 6);
  EXPECT_THROW(compute_metrics({0}, {0, 1}, 2), InvalidArgument);
}

TEST(Metrics, MultiLabelAndUnlabelledPredictions) {
  Eigen::MatrixXd t(2, 2), p(2, 2);
  t << 1, 1, 0, 1;
  p << 1, 0, 1, 1;
  const Metrics m = compute_multilabel_metrics(t, p);
  EXPECT_NEAR(m.micro_precision, 100.0 * 2 / 3, 1e-12);
  EXPECT_NEAR(m.micro_recall, 100.0 * 2 / 3, 1e-12);
  // A node left unlabelled lowers recall, not precision.
  const Metrics u = compute_metrics({0, 1}, {0, -1}, 2);
  EXPECT_NEAR(u.micro_precision, 100.0, 1e-12);
  EXPECT_NEAR(u.micro_recall, 50.0, 1e-12);
}

TEST(Metrics, FoldAverageIsTheMeanOfFolds) {
  const Metrics a = compute_metrics({0, 0}, {0, 0}, 2),
                b = compute_metrics({0, 1, 1, 1}, {0, 0, 0, 0}, 2);
  const Metrics avg = average_over_folds({a, b});
  EXPECT_NEAR(avg.micro_precision, (100.0 + 25.0) / 2, 1e-12);
  EXPECT_EQ(avg.per_class[0].predicted, 6);
  EXPECT_EQ(avg.confusion(1, 0), 3);
}

TEST(Experiment, DropUnlabelledRemovesNodesAndTheirEdges) {
  auto ds = testing::synthetic_dataset({});
  SegmentScene s = ds.scenes[0];
  s.labels[1] = -1;
  const SegmentScene d = drop_unlabelled(s);
  EXPECT_EQ(d.num_nodes(), s.num_nodes() - 1);
  EXPECT_EQ(d.num_edges(), s.num_edges() - 2 * (s.num_nodes() - 1));
  EXPECT_EQ(d.edge_features.rows(), d.num_edges());
  for (const Edge& e : d.edges) EXPECT_LT(std::max(e.i, e.j), d.num_nodes());
  EXPECT_EQ(d.segment_ids[1], s.segment_ids[2]);
}

TEST(Experiment, MakeFoldsCoversEveryScene) {
  testing::SyntheticParams sp;
  sp.scenes = 10;
  const auto ds = testing::synthetic_dataset(sp);
  const auto folds = make_folds(ds, 4);
  ASSERT_EQ(folds.size(), 4u);
  std::vector<int> seen(10, 0);
  for (const auto& f : folds) {
    EXPECT_EQ(f.train.size() + f.test.size(), 10u);
    for (int s : f.test) ++seen[s];
  }
  for (int c : seen) EXPECT_EQ(c, 1);
  EXPECT_THROW(make_folds(ds, 11), InvalidArgument);
}

TEST(Experiment, MaxClassPredictsTheTrainingMajority) {
  auto ds = testing::synthetic_dataset({});
  ExperimentParams p;
  p.variant = "max_class";
  p.folds = 3;
  const ExperimentReport r = run_experiment(ds, p);
  ASSERT_EQ(r.folds.size(), 3u);
  for (const auto& f : r.folds) {
    int predicted_classes = 0;
    for (const auto& c : f.metrics.per_class) predicted_classes += c.predicted > 0;
    EXPECT_EQ(predicted_classes, 1);
    EXPECT_NEAR(f.metrics.macro_precision, f.metrics.micro_precision, 1e-12);
  }
}

// Eight noisy synthetic scenes and a node-only protocol with a two-value C grid on 2 inner folds.
SegmentDataset leak_test_dataset() {
  testing::SyntheticParams sp;
  sp.scenes = 8;
  sp.noise = 0.5;
  return testing::synthetic_dataset(sp);
}

ExperimentParams leak_test_params() {
  ExperimentParams p;
  p.variant = "node_only";
  p.C_grid = {0.1, 10.0};
  p.inner_folds = 2;
  return p;
}

TEST(Experiment, TestScenesDoNotTouchTraining) {
  const auto ds = leak_test_dataset();
  ExperimentParams p = leak_test_params();
  p.folds = 4;
  const auto folds = make_folds(ds, 4);
  const Fold& fold = folds[1];
  // Perturb every test scene's features and labels.
  SegmentDataset changed = ds;
  for (int s : fold.test) {
    auto& sc = changed.scenes[s];
    sc.raw_node_features.array() += 100.0;
    sc.node_features.setOnes();
    for (int& l : sc.labels) l = (l + 1) % 3;
  }
  const Model a = make_fold_model(ds, fold.train, p), b = make_fold_model(changed, fold.train, p);
  EXPECT_EQ(a.features.node_binning.thresholds, b.features.node_binning.thresholds);
  EXPECT_FALSE(a.features.node_binning.empty());
  std::vector<std::pair<double, double>> sa, sb;
  EXPECT_EQ(select_C(ds, fold.train, p, &sa), select_C(changed, fold.train, p, &sb));
  EXPECT_EQ(sa, sb);
  const Model ta = train_on(ds, fold.train, p, 1.0), tb = train_on(changed, fold.train, p, 1.0);
  EXPECT_EQ((ta.w - tb.w).cwiseAbs().maxCoeff(), 0.0);
  // ...while perturbing a training scene does change the thresholds.
  SegmentDataset changed_train = ds;
  changed_train.scenes[fold.train[0]].raw_node_features.array() += 100.0;
  EXPECT_NE(make_fold_model(changed_train, fold.train, p).features.node_binning.thresholds,
            a.features.node_binning.thresholds);
}

TEST(Experiment, InnerCvChoosesNodeBinsFromTheTrainingScenesOnly) {
  const auto ds = leak_test_dataset();
  ExperimentParams p = leak_test_params();
  p.node_bins_grid = {3, 10};
  const auto folds = make_folds(ds, 4);
  const Fold& fold = folds[2];
  SegmentDataset changed = ds;
  for (int s : fold.test) {
    changed.scenes[s].raw_node_features.array() *= -3.0;
    for (int& l : changed.scenes[s].labels) l = (l + 2) % 3;
  }
  const Selection a = select_hyperparameters(ds, fold.train, p),
                  b = select_hyperparameters(changed, fold.train, p);
  ASSERT_EQ(a.candidates.size(), 4u);  // every (bins, C) pair, bins-major
  EXPECT_EQ(a.candidates[0].node_bins, 3);
  EXPECT_EQ(a.candidates[3].node_bins, 10);
  EXPECT_EQ(a.candidates[1].C, 10.0);
  ASSERT_EQ(a.node_bins.size(), 1u);
  EXPECT_TRUE(a.node_bins[0] == 3 || a.node_bins[0] == 10);
  double best = 0.0;
  for (const auto& c : a.candidates) best = std::max(best, c.accuracy);
  bool chosen_is_best = false;
  for (const auto& c : a.candidates)
    chosen_is_best |= c.C == a.C && c.node_bins == a.node_bins[0] && c.accuracy == best;
  EXPECT_TRUE(chosen_is_best);
  EXPECT_EQ(a.C, b.C);
  EXPECT_EQ(a.node_bins, b.node_bins);
  for (std::size_t c = 0; c < a.candidates.size(); ++c)
    EXPECT_EQ(a.candidates[c].accuracy, b.candidates[c].accuracy);
  // One value is that binning without a choice; a value below 1 is rejected.
  ExperimentParams one = p;
  one.node_bins_grid = {7};
  one.C = 1.0;
  const Selection single = select_hyperparameters(ds, fold.train, one);
  EXPECT_TRUE(single.candidates.empty());
  EXPECT_EQ(single.node_bins, std::vector<int>{7});
  one.node_bins_grid = {10, 0};
  EXPECT_THROW(select_hyperparameters(ds, fold.train, one), InvalidArgument);
  // The fold report states the binning its final model used, and that model has it.
  p.max_folds = 1;
  const ExperimentReport r = run_experiment(ds, p);
  ASSERT_EQ(r.folds.size(), 1u);
  EXPECT_EQ(r.folds[0].c_scores.size(), 4u);
  EXPECT_EQ(r.folds[0].c_scores_bins.size(), 4u);
  ASSERT_EQ(r.folds[0].node_bins.size(), 1u);
  ExperimentParams fixed = p;
  fixed.node_bins_grid.clear();
  fixed.node_bins = r.folds[0].node_bins;
  EXPECT_EQ(
      make_fold_model(ds, make_folds(ds, 4)[0].train, fixed).features.node_binning.bins_per_feature,
      r.folds[0].node_bins[0]);
}

// A small noisy synthetic dataset and the BCFW parsimon protocol, for the concurrency tests.
SegmentDataset noisy_dataset() {
  testing::SyntheticParams sp;
  sp.scenes = 8;
  sp.noise = 0.6;
  return testing::synthetic_dataset(sp);
}

ExperimentParams bcfw_parsimon(int passes) {
  ExperimentParams p;
  p.variant = "parsimon";
  p.trainer = "bcfw";
  p.passes = passes;
  p.inference = "exact";
  return p;
}

TEST(Experiment, ParallelCSelectionMatchesTheSerialOne) {
  const auto ds = noisy_dataset();
  ExperimentParams p = bcfw_parsimon(20);
  p.C_grid = {0.1, 1.0, 10.0};
  p.inner_folds = 3;
  const auto folds = make_folds(ds, 4);
  std::vector<std::pair<double, double>> serial, parallel;
  p.train.threads = 1;
  const double c1 = select_C(ds, folds[0].train, p, &serial);
  p.train.threads = 2;
  const double c2 = select_C(ds, folds[0].train, p, &parallel);
  EXPECT_EQ(c1, c2);
  EXPECT_EQ(serial, parallel);
  ASSERT_EQ(serial.size(), 3u);
  for (const auto& [C, score] : serial) {
    EXPECT_GE(score, 0.0);
    EXPECT_LE(score, 1.0);
  }
}

TEST(Experiment, ConcurrentFoldsGiveTheSerialReport) {
  const auto ds = noisy_dataset();
  ExperimentParams p = bcfw_parsimon(15);
  p.C_grid = {0.3, 3.0};
  p.fold_threads = 1;
  const ExperimentReport a = run_experiment(ds, p);
  p.fold_threads = 2;
  const ExperimentReport b = run_experiment(ds, p);
  ASSERT_EQ(a.folds.size(), 4u);
  ASSERT_EQ(b.folds.size(), 4u);
  EXPECT_EQ(a.metrics.micro_precision, b.metrics.micro_precision);
  EXPECT_EQ(a.metrics_qpbo.macro_recall, b.metrics_qpbo.macro_recall);
  for (std::size_t f = 0; f < 4; ++f) {
    EXPECT_EQ(a.folds[f].fold, b.folds[f].fold);
    EXPECT_EQ(a.folds[f].C, b.folds[f].C);
    EXPECT_EQ(a.folds[f].c_scores, b.folds[f].c_scores);
    EXPECT_EQ(a.folds[f].metrics.micro_precision, b.folds[f].metrics.micro_precision);
  }
  EXPECT_GT(b.wall_seconds, 0.0);
}

TEST(Experiment, RejectsMoreAssociativeColumnsThanTheDatasetHas) {
  const auto ds = testing::synthetic_dataset({});
  ExperimentParams p;
  p.variant = "parsimon";
  p.assoc_edge_columns = static_cast<int>(ds.scenes[0].edge_features.cols()) + 1;
  EXPECT_THROW(make_fold_model(ds, {0, 1}, p), InvalidArgument);
  p.assoc_edge_columns = 0;
  const Model m = make_fold_model(ds, {0, 1}, p);
  ASSERT_EQ(m.groups.size(), 1u);
  EXPECT_EQ(m.groups[0].clique, CliqueType::non_associative);
}

}  // namespace
}  // namespace scenelab
