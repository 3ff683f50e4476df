// Tests of nested stacking and the stacked context model (session 5): inside the C selection's
// inner splits the stacked columns come from the split's training scenes only, the level-2
// context inputs are the neighbour aggregates they claim on a hand-made scene, and neither the
// level-1 nor the level-2 scores of training scenes see a test scene; all of it deterministic.
#include <gtest/gtest.h>

#include <cmath>

#include "scenelab/core/error.hpp"
#include "scenelab/eval/boosted_node_model.hpp"
#include "scenelab/eval/experiment.hpp"
#include "scenelab/io/cornell.hpp"
#include "stacking_fixture.hpp"
#include "support/synthetic_scenes.hpp"

namespace scenelab {
namespace {

TEST(NestedStacking, InnerTestScenesDoNotTouchInnerTrainingColumns) {
  const SegmentDataset ds = testing::stacking_dataset();
  for (const bool context : {false, true}) {
    ExperimentParams p = testing::stacking_params();
    p.stack_context = context;
    const Fold outer = make_folds(ds, 4)[1];
    const std::vector<Fold> splits = inner_splits(outer.train, p.inner_folds, 1);
    const StackChoice choice{2, 20, context ? 1 : 0, context ? 5 : 0};
    for (const Fold& split : splits) {
      SegmentDataset changed = ds;
      testing::perturb_scenes(changed, split.test);
      const SegmentDataset a = stack_boosted_scores(ds, split, p, nullptr, &choice);
      const SegmentDataset b = stack_boosted_scores(changed, split, p, nullptr, &choice);
      const auto raw = ds.scenes[0].raw_node_features.cols();
      for (int s : split.train) {
        const Eigen::MatrixXd& x = a.scenes[static_cast<std::size_t>(s)].raw_node_features;
        ASSERT_EQ(x.cols(), raw + 3);
        EXPECT_EQ(x, b.scenes[static_cast<std::size_t>(s)].raw_node_features)
            << "context " << context << " scene " << s;
      }
      if (!context) {
        // The split's test scenes get the trees of all the split's training scenes.
        const BoostedTrees full = fit_boosted_node_model(ds, split.train, p, 2, 20);
        for (int s : split.test)
          EXPECT_EQ(a.scenes[static_cast<std::size_t>(s)].raw_node_features.rightCols(3),
                    full.predict_log_proba(node_rows(ds, {s}, p, false).x));
      }
    }
  }
}

TEST(NestedStacking, TheCSelectionBuildsOneDatasetPerInnerSplit) {
  const SegmentDataset ds = testing::stacking_dataset();
  ExperimentParams p = testing::stacking_params();
  const Fold outer = make_folds(ds, 4)[0];
  std::vector<Fold> seen;
  const StackChoice choice{1, 5, 0, 0};
  const Selection sel = select_hyperparameters(ds, outer.train, p, [&](const Fold& split) {
    seen.push_back(split);
    return stack_boosted_scores(ds, split, p, nullptr, &choice);
  });
  const std::vector<Fold> splits = inner_splits(outer.train, p.inner_folds, 1);
  ASSERT_EQ(seen.size(), splits.size());
  for (std::size_t s = 0; s < splits.size(); ++s) {
    EXPECT_EQ(seen[s].train, splits[s].train);
    EXPECT_EQ(seen[s].test, splits[s].test);
  }
  EXPECT_EQ(sel.candidates.size(), 2u);
}

TEST(NestedStacking, OuterTestScenesDoNotTouchTheStackedCSelection) {
  const SegmentDataset ds = testing::stacking_dataset();
  for (const bool context : {false, true}) {
    ExperimentParams p = testing::small_parsimon(testing::stacking_params());
    p.stack_boosted = !context;  // stack_context alone implies it
    p.stack_context = context;
    SegmentDataset changed = ds;
    testing::perturb_scenes(changed, make_folds(ds, 4)[0].test);
    const ExperimentReport a = run_experiment(ds, p), b = run_experiment(changed, p);
    ASSERT_EQ(a.folds.size(), 1u);
    EXPECT_EQ(a.folds[0].c_scores, b.folds[0].c_scores) << "context " << context;
    EXPECT_EQ(a.folds[0].C, b.folds[0].C);
    EXPECT_EQ(a.folds[0].boosted_scores, b.folds[0].boosted_scores);
    EXPECT_EQ(a.folds[0].context_scores, b.folds[0].context_scores);
    EXPECT_EQ(a.folds[0].c_scores.size(), 2u);
    EXPECT_EQ(a.folds[0].context_depth > 0, context);
    // The experiment's C selection is the nested one: rebuilt by hand from the outer fold's
    // stacked dataset and one stacked dataset per inner split at the outer fold's choice.
    ExperimentParams q = p;
    q.stack_boosted = true;
    const Fold fold = make_folds(ds, 4)[0];
    FoldReport fr;
    const SegmentDataset stacked = stack_boosted_scores(ds, fold, q, &fr);
    const StackChoice choice{fr.boosted_depth, fr.boosted_rounds, fr.context_depth,
                             fr.context_rounds};
    const Selection sel = select_hyperparameters(stacked, fold.train, q, [&](const Fold& split) {
      return stack_boosted_scores(ds, split, q, nullptr, &choice);
    });
    std::vector<std::pair<double, double>> want;
    for (const auto& c : sel.candidates) want.emplace_back(c.C, c.accuracy);
    EXPECT_EQ(a.folds[0].c_scores, want);
  }
}

// Three nodes, two classes, edges 0->1, 1->0 and 1->2 (2->1 absent); one binned edge feature of
// 4 cumulative bins holding the vertical displacement: 0->1 has 4 indicators set (node 0 far
// below node 1), 1->0 none, 1->2 three (node 2 above node 1).
TEST(StackedContext, NeighbourAggregatesOnAHandMadeScene) {
  SegmentScene scene;
  scene.name = "hand";
  scene.labels = {0, 1, 0};
  scene.segment_ids = {1, 2, 3};
  scene.edges = {{0, 1}, {1, 0}, {1, 2}};
  scene.edge_features.resize(3, 4);
  scene.edge_features << 1, 1, 1, 1, 0, 0, 0, 0, 0, 1, 1, 1;
  Eigen::MatrixXd x(3, 1);
  x << 10, 20, 30;
  Eigen::MatrixXd p(3, 2);
  p << 0.9, 0.1, 0.2, 0.8, 0.6, 0.4;
  const Eigen::MatrixXd lp = p.array().log();
  const Eigen::MatrixXd plain = context_features(scene, x, lp, -1, 4);
  ASSERT_EQ(plain.rows(), 3);
  ASSERT_EQ(plain.cols(), 1 + 2 + 2 * 2 + 1);
  EXPECT_EQ(plain.col(0), x.col(0));
  EXPECT_EQ(plain.middleCols(1, 2), lp);
  // Node 0: neighbour 1. Node 1: neighbours 0 and 2. Node 2: neighbour 1.
  auto expect_row = [](const Eigen::MatrixXd& m, int row, int col, std::vector<double> want) {
    for (std::size_t t = 0; t < want.size(); ++t)
      EXPECT_NEAR(m(row, col + static_cast<int>(t)), want[t], 1e-12)
          << "row " << row << " column " << col + static_cast<int>(t);
  };
  expect_row(plain, 0, 3, {0.2, 0.8, 0.2, 0.8, 1});
  expect_row(plain, 1, 3, {0.75, 0.25, 0.9, 0.4, 2});
  expect_row(plain, 2, 3, {0.2, 0.8, 0.2, 0.8, 1});
  // With the vertical split: groups all, above, below (mean K, max K, count each).
  const Eigen::MatrixXd v = context_features(scene, x, lp, 0, 4);
  ASSERT_EQ(v.cols(), 1 + 2 + 3 * 5);
  EXPECT_EQ(v.leftCols(8), plain);
  expect_row(v, 0, 8, {0.2, 0.8, 0.2, 0.8, 1});  // node 1 is above node 0
  expect_row(v, 0, 13, {0, 0, 0, 0, 0});
  expect_row(v, 1, 8, {0.6, 0.4, 0.6, 0.4, 1});   // node 2 above node 1
  expect_row(v, 1, 13, {0.9, 0.1, 0.9, 0.1, 1});  // node 0 below node 1 (edge 1->0)
  expect_row(v, 2, 8, {0, 0, 0, 0, 0});
  expect_row(v, 2, 13, {0.2, 0.8, 0.2, 0.8, 1});  // reverse of 1->2: node 1 below node 2
  // A feature beyond the edge columns is an error naming the scene.
  EXPECT_THROW(context_features(scene, x, lp, 1, 4), InvalidArgument);
  EXPECT_THROW(context_features(scene, x.topRows(2), lp, -1, 4), InvalidArgument);
  // An index whose column (index x bins) overflows int is rejected too, not read.
  EXPECT_THROW(context_features(scene, x, lp, 1 << 30, 4), InvalidArgument);
}

TEST(StackedContext, BadVerticalFeatureIsRejectedBeforeAnyFit) {
  SegmentDataset ds = testing::stacking_dataset();
  ExperimentParams p = testing::stacking_params();
  p.stack_context = true;
  p.context_vertical_feature = 214748365;  // x 4 bins wraps a 32-bit int
  const Fold fold = make_folds(ds, 4)[0];
  EXPECT_THROW(stack_boosted_scores(ds, fold, p), InvalidArgument);
  p.context_vertical_feature = 1;
  ds.edge_binned = false;  // the split counts binned indicators
  EXPECT_THROW(stack_boosted_scores(ds, fold, p), InvalidArgument);
}

TEST(StackedContext, LevelTwoScoresAreOutOfFoldAndTestScenesNeverEnter) {
  const SegmentDataset ds = testing::stacking_dataset();
  ExperimentParams p = testing::stacking_params();
  p.stack_context = true;
  p.context_vertical_feature = 1;  // synthetic feature 1: label_i - label_j, exercises the split
  const Fold fold = make_folds(ds, 4)[2];
  SegmentDataset changed = ds;
  testing::perturb_scenes(changed, fold.test);
  FoldReport ra, rb;
  const SegmentDataset a = stack_boosted_scores(ds, fold, p, &ra);
  const SegmentDataset b = stack_boosted_scores(changed, fold, p, &rb);
  for (int s : fold.train)
    EXPECT_EQ(a.scenes[static_cast<std::size_t>(s)].raw_node_features,
              b.scenes[static_cast<std::size_t>(s)].raw_node_features);
  EXPECT_GT(ra.context_depth, 0);
  EXPECT_EQ(ra.context_scores.size(), 4u);
  EXPECT_EQ(ra.context_scores, rb.context_scores);
  EXPECT_EQ(ra.boosted_scores, rb.boosted_scores);
  EXPECT_EQ(a.node_feature_names.back(), "context_log_p_c2");
  // Deterministic: the same inputs give bit-identical columns.
  const SegmentDataset again = stack_boosted_scores(ds, fold, p);
  for (std::size_t s = 0; s < ds.scenes.size(); ++s)
    EXPECT_EQ(a.scenes[s].raw_node_features, again.scenes[s].raw_node_features);
  // Rebuilt by hand: level 1's out-of-fold scores -> context rows -> level 2 fitted on the
  // training scenes; the test scenes through level 1's and level 2's full models.
  ExperimentParams one = p;
  one.boosted.depth_grid = {ra.boosted_depth};
  one.boosted.rounds_grid = {ra.boosted_rounds};
  const BoostedSelection l1 = select_boosted_trees(ds, fold.train, one);
  std::vector<Eigen::MatrixXd> ctx;
  Eigen::MatrixXd all_x;
  std::vector<int> all_labels;
  for (std::size_t t = 0; t < fold.train.size(); ++t) {
    const int s = fold.train[t];
    const Eigen::MatrixXd c =
        context_features(ds.scenes[static_cast<std::size_t>(s)], node_rows(ds, {s}, p, false).x,
                         l1.out_of_fold_log_proba[t], 1, 4);
    Eigen::MatrixXd grown(all_x.rows() + c.rows(), c.cols());
    if (all_x.rows() > 0) grown.topRows(all_x.rows()) = all_x;
    grown.bottomRows(c.rows()) = c;
    all_x = grown;
    for (int l : ds.scenes[static_cast<std::size_t>(s)].labels) all_labels.push_back(l);
  }
  BoostedTreesParams tp = p.boosted.trees;
  tp.max_depth = ra.context_depth;
  tp.rounds = ra.context_rounds;
  const BoostedTrees level2 = fit_boosted_trees(all_x, all_labels, 3, tp);
  const BoostedTrees level1 =
      fit_boosted_node_model(ds, fold.train, p, ra.boosted_depth, ra.boosted_rounds);
  for (int s : fold.test) {
    const Eigen::MatrixXd xs = node_rows(ds, {s}, p, false).x;
    const Eigen::MatrixXd c = context_features(ds.scenes[static_cast<std::size_t>(s)], xs,
                                               level1.predict_log_proba(xs), 1, 4);
    EXPECT_EQ(a.scenes[static_cast<std::size_t>(s)].raw_node_features.rightCols(3),
              level2.predict_log_proba(c))
        << "scene " << s;
  }
}

TEST(StackedContext, NodeOnlyContextClassifierAndOptions) {
  const SegmentDataset ds = testing::stacking_dataset();
  ExperimentParams p = testing::stacking_params();
  p.stack_boosted = false;
  p.node_model = "gbt";
  p.stack_context = true;
  p.max_folds = 2;
  EXPECT_NO_THROW(check_boosted_options(p));
  const ExperimentReport r = run_experiment(ds, p);
  ASSERT_EQ(r.folds.size(), 2u);
  for (const auto& f : r.folds) {
    EXPECT_GT(f.context_depth, 0);
    EXPECT_GT(f.boosted_depth, 0);
    EXPECT_EQ(f.scenes, 2);
  }
  EXPECT_GT(r.metrics.micro_precision, 50.0);  // three balanced classes: well above chance
  ExperimentParams bad = testing::stacking_params();
  bad.context_vertical_feature = 1;  // needs stack_context
  EXPECT_THROW(check_boosted_options(bad), InvalidArgument);
  bad.stack_context = true;
  bad.context_vertical_feature = -2;
  EXPECT_THROW(check_boosted_options(bad), InvalidArgument);
  bad = testing::stacking_params();
  bad.variant = "parsimon";
  bad.init_from_node_only = true;  // its node-only C selection would not be nested
  EXPECT_THROW(check_boosted_options(bad), InvalidArgument);
  bad.node_only_C = 1.0;
  EXPECT_NO_THROW(check_boosted_options(bad));
  bad = testing::stacking_params();
  bad.stack_boosted = false;
  bad.stack_context = true;
  bad.variant = "max_class";
  EXPECT_THROW(check_boosted_options(bad), InvalidArgument);
}

// The data fact behind --context-vertical-feature 37 on home (docs/learning.md, "Vertical
// split"): raw edge feature 37 is antisymmetric (the two directions' indicator counts sum to the
// bin count) and its count falls as c_iz - c_jz grows (centroid_z: raw node feature 15).
TEST(StackedContextHome, EdgeFeature37IsTheSignedVerticalDisplacement) {
  const SegmentDataset ds = read_cornell("../shared/data/cornell/home");
  const int bins = ds.bins_per_feature, v = 37;
  ASSERT_EQ(bins, 10);
  long pairs = 0, antisymmetric = 0, decided = 0, agree = 0;
  for (const SegmentScene& sc : ds.scenes) {
    ASSERT_GE(sc.edge_features.cols(), (v + 1) * bins);
    std::vector<std::vector<int>> count(
        static_cast<std::size_t>(sc.num_nodes()),
        std::vector<int>(static_cast<std::size_t>(sc.num_nodes()), -1));
    for (int e = 0; e < sc.num_edges(); ++e) {
      int c = 0;
      for (int b = 0; b < bins; ++b) c += sc.edge_features(e, v * bins + b) > 0.5;
      const Edge& edge = sc.edges[static_cast<std::size_t>(e)];
      count[static_cast<std::size_t>(edge.i)][static_cast<std::size_t>(edge.j)] = c;
      if (2 * c == bins) continue;
      ++decided;
      const bool j_above = sc.raw_node_features(edge.j, 15) > sc.raw_node_features(edge.i, 15);
      agree += j_above == (2 * c > bins);
    }
    for (int i = 0; i < sc.num_nodes(); ++i)
      for (int j = i + 1; j < sc.num_nodes(); ++j) {
        const int a = count[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
        const int b = count[static_cast<std::size_t>(j)][static_cast<std::size_t>(i)];
        if (a < 0 || b < 0) continue;
        ++pairs;
        antisymmetric += std::abs(a + b - bins) <= 1;
      }
  }
  EXPECT_GT(pairs, 3000);
  EXPECT_GT(static_cast<double>(antisymmetric) / static_cast<double>(pairs), 0.99);
  EXPECT_GT(decided, 5000);
  EXPECT_GT(static_cast<double>(agree) / static_cast<double>(decided), 0.9);
}

}  // namespace
}  // namespace scenelab
