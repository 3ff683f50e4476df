// Tests of committee test scores in stacking (session 6, `stack_test_scores` "committee"): the
// test scenes' stacked columns are the log of the mean class probabilities of the inner-fold
// trees that scored the training scenes (recomputed here by hand, both levels), no test scene
// touches a training column or a committee member (outer fold and nested inner splits), the
// default refit mode is unchanged, and bad option values are rejected.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "scenelab/core/error.hpp"
#include "scenelab/eval/boosted_node_model.hpp"
#include "scenelab/eval/experiment.hpp"
#include "stacking_fixture.hpp"
#include "support/run_cli.hpp"
#include "support/synthetic_scenes.hpp"

namespace scenelab {
namespace {

ExperimentParams committee_params(bool context) {
  ExperimentParams p = testing::stacking_params();
  p.stack_context = context;
  p.stack_test_scores = "committee";
  return p;
}

// log of the mean of the members' probabilities, from predict_proba (another arithmetic path
// than the library's log-mean-exp of log-probabilities).
Eigen::MatrixXd mean_proba_log(const std::vector<BoostedTrees>& members, const Eigen::MatrixXd& x,
                               int rounds) {
  Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(x.rows(), members.at(0).num_classes());
  for (const BoostedTrees& m : members) sum += m.predict_proba(x, rounds);
  return (sum / static_cast<double>(members.size())).array().log().matrix();
}

const Eigen::MatrixXd& columns(const SegmentDataset& ds, int s) {
  return ds.scenes[static_cast<std::size_t>(s)].raw_node_features;
}

TEST(CommitteeStacking, LevelOneTestColumnsAreTheMeanOfTheInnerModelsProbabilities) {
  const SegmentDataset ds = testing::stacking_dataset();
  const ExperimentParams p = committee_params(false);
  const Fold fold = make_folds(ds, 4)[1];
  FoldReport r;
  const SegmentDataset st = stack_boosted_scores(ds, fold, p, &r);
  ASSERT_GT(r.boosted_depth, 0);
  // The inner models of the selection: fitted at the grid's largest rounds, scored staged.
  std::vector<std::vector<int>> held;
  const auto sets = testing::inner_training_sets(fold.train, p.boosted.inner_folds, &held);
  ASSERT_EQ(sets.size(), 3u);
  std::vector<BoostedTrees> members;
  for (const auto& t : sets)
    members.push_back(
        fit_boosted_node_model(ds, t, p, r.boosted_depth, p.boosted.rounds_grid.back()));
  const auto raw = ds.scenes[0].raw_node_features.cols();
  // Training scenes: each one's own held-out member (the same trees as the committee's).
  for (std::size_t f = 0; f < held.size(); ++f)
    for (int s : held[f]) {
      ASSERT_EQ(columns(st, s).cols(), raw + 3);
      EXPECT_EQ(columns(st, s).rightCols(3),
                members[f].predict_log_proba(node_rows(ds, {s}, p, false).x, r.boosted_rounds))
          << "scene " << s;
    }
  // Test scenes: the committee's mean probability, a distribution in every row.
  const BoostedTrees full =
      fit_boosted_node_model(ds, fold.train, p, r.boosted_depth, r.boosted_rounds);
  bool differs_from_refit = false;
  for (int s : fold.test) {
    const Eigen::MatrixXd x = node_rows(ds, {s}, p, false).x;
    const Eigen::MatrixXd got = columns(st, s).rightCols(3);
    const Eigen::MatrixXd want = mean_proba_log(members, x, r.boosted_rounds);
    EXPECT_LT((got - want).cwiseAbs().maxCoeff(), 1e-12) << "scene " << s;
    EXPECT_EQ(got, committee_log_proba(members, x, r.boosted_rounds));
    for (Eigen::Index i = 0; i < got.rows(); ++i)
      EXPECT_NEAR(got.row(i).array().exp().sum(), 1.0, 1e-12);
    differs_from_refit |= (got - full.predict_log_proba(x)).cwiseAbs().maxCoeff() > 1e-6;
  }
  EXPECT_TRUE(differs_from_refit);
  // An empty committee is an error, not a row of NaNs.
  EXPECT_THROW(committee_log_proba({}, Eigen::MatrixXd::Zero(1, 4), 1), InvalidArgument);
}

TEST(CommitteeStacking, ContextTestColumnsAreTheLevelTwoCommitteeOnLevelOneCommitteeInputs) {
  const SegmentDataset ds = testing::stacking_dataset();
  const ExperimentParams p = committee_params(true);
  const Fold fold = make_folds(ds, 4)[2];
  const StackChoice choice{2, 20, 1, 5};
  const SegmentDataset st = stack_boosted_scores(ds, fold, p, nullptr, &choice);
  std::vector<std::vector<int>> held;
  const auto sets = testing::inner_training_sets(fold.train, p.boosted.inner_folds, &held);
  // Level 1 by hand: members, out-of-fold scores of the training scenes, committee on the test.
  std::vector<BoostedTrees> level1;
  for (const auto& t : sets)
    level1.push_back(fit_boosted_node_model(ds, t, p, choice.depth, choice.rounds));
  std::vector<Eigen::MatrixXd> ctx(ds.scenes.size());
  for (std::size_t f = 0; f < held.size(); ++f)
    for (int s : held[f]) {
      const Eigen::MatrixXd x = node_rows(ds, {s}, p, false).x;
      ctx[static_cast<std::size_t>(s)] = context_features(ds.scenes[static_cast<std::size_t>(s)], x,
                                                          level1[f].predict_log_proba(x), -1, 0);
    }
  // Level 2 by hand: one member per inner training set, on the labelled context rows.
  std::vector<BoostedTrees> level2;
  for (const auto& t : sets) {
    long n = 0;
    for (int s : t)
      for (int l : ds.scenes[static_cast<std::size_t>(s)].labels) n += l >= 0;
    Eigen::MatrixXd x(n, ctx[static_cast<std::size_t>(t[0])].cols());
    std::vector<int> labels;
    for (int s : t) {
      const auto& scene = ds.scenes[static_cast<std::size_t>(s)];
      for (int i = 0; i < scene.num_nodes(); ++i)
        if (scene.labels[static_cast<std::size_t>(i)] >= 0) {
          x.row(static_cast<Eigen::Index>(labels.size())) = ctx[static_cast<std::size_t>(s)].row(i);
          labels.push_back(scene.labels[static_cast<std::size_t>(i)]);
        }
    }
    BoostedTreesParams tp = p.boosted.trees;
    tp.max_depth = 1;
    tp.rounds = 5;
    level2.push_back(fit_boosted_trees(x, labels, 3, tp));
  }
  for (std::size_t f = 0; f < held.size(); ++f)
    for (int s : held[f])
      EXPECT_EQ(columns(st, s).rightCols(3),
                level2[f].predict_log_proba(ctx[static_cast<std::size_t>(s)]))
          << "scene " << s;
  for (int s : fold.test) {
    const Eigen::MatrixXd x = node_rows(ds, {s}, p, false).x;
    const Eigen::MatrixXd in = context_features(ds.scenes[static_cast<std::size_t>(s)], x,
                                                mean_proba_log(level1, x, choice.rounds), -1, 0);
    EXPECT_LT((columns(st, s).rightCols(3) - mean_proba_log(level2, in, 5)).cwiseAbs().maxCoeff(),
              1e-9)
        << "scene " << s;
  }
}

TEST(CommitteeStacking, TestScenesTouchNoTrainingColumnOrCommitteeMember) {
  const SegmentDataset ds = testing::stacking_dataset();
  for (const bool context : {false, true}) {
    const ExperimentParams p = committee_params(context);
    const Fold fold = make_folds(ds, 4)[0];
    ASSERT_EQ(fold.test.size(), 2u);
    // One test scene's features, edges and labels changed: the training columns, the selection
    // and the other test scene's committee columns (so every member) stay.
    SegmentDataset changed = ds;
    testing::perturb_scenes(changed, {fold.test[0]}, true);
    FoldReport ra, rb;
    const SegmentDataset a = stack_boosted_scores(ds, fold, p, &ra);
    const SegmentDataset b = stack_boosted_scores(changed, fold, p, &rb);
    for (int s : fold.train) EXPECT_EQ(columns(a, s), columns(b, s)) << context << " " << s;
    EXPECT_EQ(columns(a, fold.test[1]), columns(b, fold.test[1]));
    // The perturbation is seen in the stacked scores themselves, not only in the raw features.
    EXPECT_NE(columns(a, fold.test[0]).rightCols(3), columns(b, fold.test[0]).rightCols(3));
    EXPECT_EQ(ra.boosted_scores, rb.boosted_scores);
    EXPECT_EQ(ra.context_scores, rb.context_scores);
    // Labels of every test scene changed: nothing at all moves.
    SegmentDataset relabelled = ds;
    testing::perturb_scenes(relabelled, fold.test, false);
    const SegmentDataset c = stack_boosted_scores(relabelled, fold, p);
    for (std::size_t s = 0; s < ds.scenes.size(); ++s)
      EXPECT_EQ(columns(a, static_cast<int>(s)), columns(c, static_cast<int>(s)));
    // Nested: an inner split's columns and committee come from its training scenes only.
    const StackChoice choice{ra.boosted_depth, ra.boosted_rounds, ra.context_depth,
                             ra.context_rounds};
    for (const Fold& split : inner_splits(fold.train, p.inner_folds, 1)) {
      ASSERT_GE(split.test.size(), 2u);
      SegmentDataset inner = ds;
      testing::perturb_scenes(inner, {split.test[0]}, true);
      testing::perturb_scenes(inner, fold.test, true);  // the outer test scenes too
      SegmentDataset outer_only = ds;
      testing::perturb_scenes(outer_only, fold.test, true);
      const SegmentDataset x = stack_boosted_scores(ds, split, p, nullptr, &choice);
      const SegmentDataset y = stack_boosted_scores(inner, split, p, nullptr, &choice);
      const SegmentDataset z = stack_boosted_scores(outer_only, split, p, nullptr, &choice);
      for (int s : split.train) EXPECT_EQ(columns(x, s), columns(y, s));
      for (std::size_t t = 1; t < split.test.size(); ++t)
        EXPECT_EQ(columns(x, split.test[t]), columns(y, split.test[t]));
      for (int s : split.train) EXPECT_EQ(columns(x, s), columns(z, s));
      for (int s : split.test) EXPECT_EQ(columns(x, s), columns(z, s));
    }
  }
}

TEST(CommitteeStacking, RefitModeIsTheDefaultAndUnchanged) {
  const SegmentDataset ds = testing::stacking_dataset();
  const ExperimentParams refit = testing::stacking_params();
  EXPECT_EQ(refit.stack_test_scores, "refit");
  const ExperimentParams committee = committee_params(false);
  const Fold fold = make_folds(ds, 4)[3];
  FoldReport rr, rc;
  const SegmentDataset a = stack_boosted_scores(ds, fold, refit, &rr);
  const SegmentDataset b = stack_boosted_scores(ds, fold, committee, &rc);
  // Refit: the test scenes get the trees refitted on all training scenes; the training columns
  // and the selection are the same in both modes (only the test scenes' source differs).
  const BoostedTrees full =
      fit_boosted_node_model(ds, fold.train, refit, rr.boosted_depth, rr.boosted_rounds);
  for (int s : fold.test)
    EXPECT_EQ(columns(a, s).rightCols(3),
              full.predict_log_proba(node_rows(ds, {s}, refit, false).x));
  for (int s : fold.train) EXPECT_EQ(columns(a, s), columns(b, s));
  EXPECT_EQ(rr.boosted_scores, rc.boosted_scores);
  EXPECT_EQ(rr.boosted_depth, rc.boosted_depth);
  EXPECT_EQ(rr.boosted_rounds, rc.boosted_rounds);
}

TEST(CommitteeStacking, ExperimentsRunWithCommitteeScores) {
  const SegmentDataset ds = testing::stacking_dataset();
  const ExperimentParams p = testing::small_parsimon(committee_params(false));
  SegmentDataset changed = ds;
  testing::perturb_scenes(changed, make_folds(ds, 4)[0].test, true);
  const ExperimentReport a = run_experiment(ds, p), b = run_experiment(changed, p);
  ASSERT_EQ(a.folds.size(), 1u);
  EXPECT_EQ(a.folds[0].c_scores.size(), 2u);
  EXPECT_EQ(a.folds[0].c_scores, b.folds[0].c_scores);  // nested: outer test scenes never enter
  EXPECT_EQ(a.folds[0].C, b.folds[0].C);
  EXPECT_GT(a.metrics.micro_precision, 0.0);
  // The node-only context classifier: the argmax of the level-2 committee's test columns.
  ExperimentParams q = committee_params(true);
  q.stack_boosted = false;
  q.node_model = "gbt";
  q.max_folds = 1;
  const ExperimentReport r = run_experiment(ds, q);
  const Fold fold = make_folds(ds, 4)[0];
  const StackedScores st = stacked_scores(ds, fold.train, fold.test, q);
  long correct = 0, total = 0;
  for (std::size_t t = 0; t < fold.test.size(); ++t) {
    const auto& labels = ds.scenes[static_cast<std::size_t>(fold.test[t])].labels;
    for (std::size_t i = 0; i < labels.size(); ++i) {
      if (labels[i] < 0) continue;
      Eigen::Index arg = 0;
      st.test[t].row(static_cast<Eigen::Index>(i)).maxCoeff(&arg);
      correct += arg == labels[i];
      ++total;
    }
  }
  ASSERT_EQ(r.folds.size(), 1u);
  EXPECT_DOUBLE_EQ(r.folds[0].metrics.micro_precision,
                   100.0 * static_cast<double>(correct) / static_cast<double>(total));
}

TEST(CommitteeStacking, BadOptionValuesAreRejected) {
  ExperimentParams p = testing::stacking_params();
  for (const char* bad : {"", "Committee", "mean", "refit "}) {
    p.stack_test_scores = bad;
    EXPECT_THROW(check_boosted_options(p), InvalidArgument) << "'" << bad << "'";
  }
  p.stack_test_scores = "committee";
  EXPECT_NO_THROW(check_boosted_options(p));
  p.stack_boosted = false;  // nothing stacked: nothing to score by committee
  EXPECT_THROW(check_boosted_options(p), InvalidArgument);
  p.node_model = "gbt";  // the node-only boosted trees have no stacked scores either
  EXPECT_THROW(check_boosted_options(p), InvalidArgument);
  p.stack_context = true;  // the node-only context classifier has
  EXPECT_NO_THROW(check_boosted_options(p));
  p = testing::stacking_params();
  p.variant = "parsimon";
  p.stack_boosted = false;
  p.stack_context = true;  // implies stacking
  p.stack_test_scores = "committee";
  EXPECT_NO_THROW(check_boosted_options(p));
  // The CLI rejects them before reading any data.
  int status = 0;
  const std::string home = "../shared/data/cornell/home --variant parsimon --folds 4";
  std::string out =
      testing::run_cli("evaluate " + home + " --stack-gbt --stack-test-scores mean", &status, true);
  EXPECT_NE(status, 0);
  EXPECT_NE(out.find("stack test scores must be refit or committee"), std::string::npos) << out;
  out = testing::run_cli("evaluate " + home + " --stack-test-scores committee", &status, true);
  EXPECT_NE(status, 0);
  EXPECT_NE(out.find("needs stacked scores"), std::string::npos) << out;
}

}  // namespace
}  // namespace scenelab
