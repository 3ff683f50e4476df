// Tests of the boosted-tree node model in the experiments: stacking never lets a test scene touch
// a training step (scores, thresholds, selection, weights), training scenes are scored out of
// fold, the test scenes by the model of all training scenes, and the options are checked.
#include <gtest/gtest.h>

#include <cmath>

#include "scenelab/core/error.hpp"
#include "scenelab/eval/boosted_node_model.hpp"
#include "scenelab/eval/experiment.hpp"
#include "scenelab/model/model_file.hpp"
#include "stacking_fixture.hpp"
#include "support/synthetic_scenes.hpp"

namespace scenelab {
namespace {

TEST(BoostedStacking, TestScenesDoNotTouchTraining) {
  const SegmentDataset ds = testing::stacking_dataset();
  const ExperimentParams p = testing::stacking_params();
  const Fold fold = make_folds(ds, 4)[1];
  SegmentDataset changed = ds;
  for (int s : fold.test) {
    auto& sc = changed.scenes[static_cast<std::size_t>(s)];
    sc.raw_node_features.array() += 100.0;
    sc.node_features.setOnes();
    for (int& l : sc.labels) l = (l + 1) % 3;
  }
  FoldReport ra, rb;
  const SegmentDataset sa = stack_boosted_scores(ds, fold, p, &ra);
  const SegmentDataset sb = stack_boosted_scores(changed, fold, p, &rb);
  const int raw = static_cast<int>(ds.scenes[0].raw_node_features.cols());
  for (int s : fold.train) {
    const Eigen::MatrixXd& a = sa.scenes[static_cast<std::size_t>(s)].raw_node_features;
    ASSERT_EQ(a.cols(), raw + 3);  // the raw features, then one log-probability per class
    EXPECT_EQ(a.leftCols(raw), ds.scenes[static_cast<std::size_t>(s)].raw_node_features);
    EXPECT_EQ(a, sb.scenes[static_cast<std::size_t>(s)].raw_node_features) << "scene " << s;
    for (Eigen::Index i = 0; i < a.rows(); ++i)
      EXPECT_NEAR(a.row(i).tail(3).array().exp().sum(), 1.0, 1e-9);
  }
  EXPECT_GT(ra.boosted_depth, 0);
  EXPECT_EQ(ra.boosted_depth, rb.boosted_depth);
  EXPECT_EQ(ra.boosted_rounds, rb.boosted_rounds);
  EXPECT_EQ(ra.boosted_scores, rb.boosted_scores);
  ASSERT_EQ(ra.boosted_scores.size(), 4u);
  // Thresholds, C selection and weights of the stacked MRF see the training scenes only.
  const Model ma = make_fold_model(sa, fold.train, p), mb = make_fold_model(sb, fold.train, p);
  EXPECT_EQ(ma.features.node_binning.num_raw_features(), raw + 3);
  EXPECT_EQ(ma.features.node_binning.thresholds, mb.features.node_binning.thresholds);
  std::vector<std::pair<double, double>> ca, cb;
  EXPECT_EQ(select_C(sa, fold.train, p, &ca), select_C(sb, fold.train, p, &cb));
  EXPECT_EQ(ca, cb);
  const Model ta = train_on(sa, fold.train, p, 1.0), tb = train_on(sb, fold.train, p, 1.0);
  EXPECT_EQ((ta.w - tb.w).cwiseAbs().maxCoeff(), 0.0);
  // The test scenes are scored by the model of all training scenes at the chosen grid point.
  const BoostedTrees full =
      fit_boosted_node_model(ds, fold.train, p, ra.boosted_depth, ra.boosted_rounds);
  for (int s : fold.test) {
    const NodeRows rows = node_rows(ds, {s}, p, false);
    const Eigen::MatrixXd& got = sa.scenes[static_cast<std::size_t>(s)].raw_node_features;
    EXPECT_EQ(got.rightCols(3), full.predict_log_proba(rows.x)) << "scene " << s;
  }
}

TEST(BoostedStacking, TrainingScenesAreScoredOutOfFold) {
  const SegmentDataset ds = testing::stacking_dataset();
  ExperimentParams p = testing::stacking_params();
  p.boosted.depth_grid = {2};  // one candidate: the selection cannot change
  p.boosted.rounds_grid = {20};
  const Fold fold = make_folds(ds, 4)[0];
  // Relabel one training scene: its own scores come from a model that never saw it, so they
  // stay; scenes of the other inner folds were scored by models that saw it, so some change.
  const int t = fold.train[0];
  SegmentDataset changed = ds;
  for (int& l : changed.scenes[static_cast<std::size_t>(t)].labels) l = (l + 1) % 3;
  const SegmentDataset sa = stack_boosted_scores(ds, fold, p);
  const SegmentDataset sb = stack_boosted_scores(changed, fold, p);
  EXPECT_EQ(sa.scenes[static_cast<std::size_t>(t)].raw_node_features,
            sb.scenes[static_cast<std::size_t>(t)].raw_node_features);
  bool others_changed = false;
  for (int s : fold.train)
    if (s != t)
      others_changed |= sa.scenes[static_cast<std::size_t>(s)].raw_node_features !=
                        sb.scenes[static_cast<std::size_t>(s)].raw_node_features;
  EXPECT_TRUE(others_changed);
}

TEST(BoostedStacking, RealValuedScoresAreUnbinnedInputsAndDoNotLeak) {
  const SegmentDataset ds = testing::stacking_dataset();
  ExperimentParams p = testing::stacking_params();
  p.stack_boosted_real = true;
  const Fold fold = make_folds(ds, 4)[2];
  SegmentDataset changed = ds;
  for (int s : fold.test) {
    changed.scenes[static_cast<std::size_t>(s)].raw_node_features.array() *= -2.0;
    for (int& l : changed.scenes[static_cast<std::size_t>(s)].labels) l = (l + 2) % 3;
  }
  const SegmentDataset sa = stack_boosted_scores(ds, fold, p);
  const SegmentDataset sb = stack_boosted_scores(changed, fold, p);
  const int raw = static_cast<int>(ds.scenes[0].raw_node_features.cols());
  const Model m = make_fold_model(sa, fold.train, p);
  EXPECT_EQ(m.features.node_binning.num_raw_features(), raw);  // only the raw features binned
  EXPECT_EQ(m.features.node_real_features, (std::vector<int>{raw, raw + 1, raw + 2}));
  EXPECT_EQ(m.num_node_inputs(), raw * m.features.node_binning.bins_per_feature + 3 + 1);
  // The log-probabilities (clamped at log 1e-6) are the inputs before the bias, as they are.
  const SegmentScene& scene = sa.scenes[static_cast<std::size_t>(fold.test[0])];
  const PreparedScene prepared = prepare_scene(m, scene);
  const Eigen::MatrixXd got = prepared.x.middleCols(prepared.x.cols() - 4, 3);
  EXPECT_EQ(got, scene.raw_node_features.rightCols(3));
  EXPECT_GE(got.minCoeff(), std::log(1e-6));
  EXPECT_LE(got.maxCoeff(), 0.0);
  const Model ta = train_on(sa, fold.train, p, 1.0), tb = train_on(sb, fold.train, p, 1.0);
  EXPECT_EQ((ta.w - tb.w).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_GT(ta.w.cwiseAbs().maxCoeff(), 0.0);
  // Scores only: the K score columns are the only binned (and real-valued) node inputs.
  ExperimentParams only = p;
  only.stack_boosted_only = true;
  const Model mo = make_fold_model(sa, fold.train, only);
  EXPECT_EQ(mo.features.node_features, (std::vector<int>{raw, raw + 1, raw + 2}));
  EXPECT_EQ(mo.features.node_binning.num_raw_features(), 3);
  EXPECT_EQ(mo.num_node_inputs(), 3 * mo.features.node_binning.bins_per_feature + 3 + 1);
  const Model oa = train_on(sa, fold.train, only, 1.0), ob = train_on(sb, fold.train, only, 1.0);
  EXPECT_EQ((oa.w - ob.w).cwiseAbs().maxCoeff(), 0.0);
  // Such a model is evaluate-only: a model file cannot hold its inputs.
  EXPECT_THROW(model_to_text(ta), ModelError);
  ExperimentParams bad = p;
  bad.stack_boosted = false;
  EXPECT_THROW(check_boosted_options(bad), InvalidArgument);
}

TEST(BoostedNodeModel, NodeOnlyExperimentAndStackedContextModel) {
  const SegmentDataset ds = testing::stacking_dataset();
  ExperimentParams p = testing::stacking_params();
  p.stack_boosted = false;
  p.node_model = "gbt";
  p.max_folds = 2;
  const ExperimentReport r = run_experiment(ds, p);
  ASSERT_EQ(r.folds.size(), 2u);
  for (const auto& f : r.folds) {
    EXPECT_TRUE(f.boosted_depth == 1 || f.boosted_depth == 2);
    EXPECT_TRUE(f.boosted_rounds == 5 || f.boosted_rounds == 20);
    EXPECT_EQ(f.boosted_scores.size(), 4u);
    EXPECT_GE(f.metrics.micro_precision, 0.0);
    EXPECT_LE(f.metrics.micro_precision, 100.0);
  }
  EXPECT_GT(r.metrics.micro_precision, 50.0);  // three balanced classes: well above chance
  // A stacked parsimon model runs end to end with the per-fold scores.
  ExperimentParams q = testing::stacking_params();
  q.variant = "parsimon";
  q.trainer = "bcfw";
  q.passes = 10;
  q.inference = "exact";
  q.C = 1.0;
  q.max_folds = 1;
  const ExperimentReport s = run_experiment(ds, q);
  ASSERT_EQ(s.folds.size(), 1u);
  EXPECT_GT(s.folds[0].boosted_depth, 0);
  EXPECT_GT(s.metrics.micro_precision, 0.0);
}

TEST(BoostedNodeModel, OptionsThatDoNotFitAreRejected) {
  ExperimentParams p;
  p.node_model = "forest";
  EXPECT_THROW(check_boosted_options(p), InvalidArgument);
  p.node_model = "gbt";
  p.variant = "parsimon";
  EXPECT_THROW(check_boosted_options(p), InvalidArgument);
  p.variant = "node_only";
  EXPECT_NO_THROW(check_boosted_options(p));
  p.label_space = LabelSpace::attributes;
  EXPECT_THROW(check_boosted_options(p), InvalidArgument);
  p = ExperimentParams{};
  p.stack_boosted = true;
  EXPECT_NO_THROW(check_boosted_options(p));
  p.rebin_nodes = false;
  EXPECT_THROW(check_boosted_options(p), InvalidArgument);
  p.rebin_nodes = true;
  p.features = "shape";
  EXPECT_THROW(check_boosted_options(p), InvalidArgument);
  p.features = "all";
  p.boosted.depth_grid = {0};
  EXPECT_THROW(check_boosted_options(p), InvalidArgument);
  p.boosted.depth_grid = {2};
  p.boosted.rounds_grid = {};
  EXPECT_THROW(check_boosted_options(p), InvalidArgument);
  p.boosted.rounds_grid = {10};
  p.boosted.trees.learning_rate = 2.0;
  EXPECT_THROW(check_boosted_options(p), InvalidArgument);
  // A dataset with binned node features only has nothing raw to boost on.
  SegmentDataset ds = testing::stacking_dataset();
  for (auto& s : ds.scenes) s.raw_node_features.resize(0, 0);
  p.boosted.trees.learning_rate = 0.1;
  EXPECT_THROW(stack_boosted_scores(ds, make_folds(ds, 4)[0], p), InvalidArgument);
}

}  // namespace
}  // namespace scenelab
