// Tests of stacked edge scores (session 7, `stack_edge_boosted`, eval/boosted_edge_model.hpp):
// the edge rows and targets on a hand-checked scene, the training scenes' columns out of fold and
// the test scenes' from trees refitted on the training scenes (recomputed here by hand), no test
// scene touching a training column or a selection (outer fold, nested inner splits, and the whole
// experiment's C selection), the column layout, the option off leaving everything as before, and
// bad combinations rejected by the library and the CLI.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "scenelab/binning/binning.hpp"
#include "scenelab/core/error.hpp"
#include "scenelab/eval/boosted_edge_model.hpp"
#include "scenelab/eval/boosted_node_model.hpp"
#include "scenelab/eval/experiment.hpp"
#include "stacking_fixture.hpp"
#include "support/run_cli.hpp"

namespace scenelab {
namespace {

// The fixture's stacking parameters with edge stacking: parsimon, 4 of the 8 binned edge
// columns (the first raw edge feature) associative.
ExperimentParams edge_params(bool nodes_too) {
  ExperimentParams p = testing::stacking_params();
  p.variant = "parsimon";
  p.stack_boosted = nodes_too;
  p.stack_edge_boosted = true;
  p.assoc_edge_columns = 4;
  p.edge_boosted.depth_grid = {1, 2};
  p.edge_boosted.rounds_grid = {5, 20};
  p.edge_boosted.inner_folds = 3;
  return p;
}

void perturb(SegmentDataset& ds, const std::vector<int>& scenes, bool features) {
  for (int s : scenes) {
    auto& sc = ds.scenes[static_cast<std::size_t>(s)];
    if (features) {
      sc.raw_node_features.array() += 100.0;
      sc.node_features.setOnes();
      sc.edge_features.setZero();
    }
    for (int& l : sc.labels) l = (l + 1) % 3;
  }
}

const Eigen::MatrixXd& edges_of(const SegmentDataset& ds, int s) {
  return ds.scenes[static_cast<std::size_t>(s)].edge_features;
}

// The contiguous inner groups of `train` (BoostedNodeParams::inner_folds), as scene indices.
std::vector<std::vector<int>> inner_sets(const std::vector<int>& train, int folds,
                                         std::vector<std::vector<int>>* held) {
  const int n = static_cast<int>(train.size()), k = std::min(folds, n);
  std::vector<std::vector<int>> out(static_cast<std::size_t>(k));
  held->assign(static_cast<std::size_t>(k), {});
  for (int f = 0; f < k; ++f)
    for (int s = 0; s < n; ++s)
      (s >= f * n / k && s < (f + 1) * n / k ? (*held)[static_cast<std::size_t>(f)]
                                             : out[static_cast<std::size_t>(f)])
          .push_back(train[static_cast<std::size_t>(s)]);
  return out;
}

TEST(EdgeStacking, EdgeRowsHoldIndicatorCountsBothEndsAndSameObjectTargets) {
  SegmentDataset ds = testing::stacking_dataset();
  SegmentScene& sc = ds.scenes[0];
  sc.labels[0] = 0;
  sc.labels[1] = 1;  // 0 and 1 are parts of one object in the fixture's label set
  sc.labels[2] = 2;
  sc.labels[3] = -1;
  const EdgeRows rows = edge_rows(ds, 0);
  const int bins = ds.bins_per_feature;
  const auto fe = sc.edge_features.cols() / bins, fn = sc.raw_node_features.cols();
  ASSERT_EQ(rows.x.rows(), sc.num_edges());
  ASSERT_EQ(rows.x.cols(), fe + 2 * fn);
  int checked = 0;
  for (int e = 0; e < sc.num_edges(); ++e) {
    const Edge& edge = sc.edges[static_cast<std::size_t>(e)];
    for (Eigen::Index f = 0; f < fe; ++f)
      EXPECT_EQ(rows.x(e, f), sc.edge_features.row(e).segment(f * bins, bins).sum());
    EXPECT_EQ(rows.x.row(e).segment(fe, fn), sc.raw_node_features.row(edge.i));
    EXPECT_EQ(rows.x.row(e).segment(fe + fn, fn), sc.raw_node_features.row(edge.j));
    const int li = sc.labels[static_cast<std::size_t>(edge.i)];
    const int lj = sc.labels[static_cast<std::size_t>(edge.j)];
    const int want = li < 0 || lj < 0 ? -1 : (li == lj || (li < 2 && lj < 2) ? 1 : 0);
    EXPECT_EQ(rows.target[static_cast<std::size_t>(e)], want) << e;
    if ((edge.i == 0 && edge.j == 1) || (edge.i == 0 && edge.j == 2) || edge.j == 3) {
      EXPECT_EQ(rows.target[static_cast<std::size_t>(e)], edge.j == 1 ? 1 : (edge.j == 2 ? 0 : -1));
      ++checked;
    }
  }
  EXPECT_GE(checked, 3);
  // A scene whose edge columns do not match its edges is an error, not a silent row of zeros.
  ds.scenes[1].edge_features.resize(0, 0);
  EXPECT_THROW(edge_rows(ds, 1), InvalidArgument);
  EXPECT_THROW(edge_rows(ds, 99), InvalidArgument);
}

TEST(EdgeStacking, TrainingColumnsAreOutOfFoldAndTestColumnsTheRefitTrees) {
  const SegmentDataset ds = testing::stacking_dataset();
  const ExperimentParams p = edge_params(false);
  const Fold fold = make_folds(ds, 4)[1];
  const EdgeStackedScores st = stacked_edge_scores(ds, fold.train, fold.test, p);
  ASSERT_GT(st.choice.depth, 0);
  ASSERT_EQ(st.selection.candidates.size(), 4u);
  // Every candidate's pooled log loss is finite and the chosen one the lowest.
  double lowest = 1e300;
  for (const auto& c : st.selection.candidates) {
    EXPECT_TRUE(std::isfinite(c.log_loss));
    lowest = std::min(lowest, c.log_loss);
  }
  for (const auto& c : st.selection.candidates)
    if (c.max_depth == st.choice.depth && c.rounds == st.choice.rounds) {
      EXPECT_EQ(c.log_loss, lowest);
    }
  // Training scenes: the inner trees fitted by hand on the other groups (at the grid's largest
  // rounds, staged at the chosen rounds).
  std::vector<std::vector<int>> held;
  const auto sets = inner_sets(fold.train, p.edge_boosted.inner_folds, &held);
  ASSERT_EQ(sets.size(), 3u);
  std::vector<Eigen::VectorXd> want(ds.scenes.size());
  for (std::size_t f = 0; f < sets.size(); ++f) {
    const BoostedTrees m =
        fit_boosted_edge_model(ds, sets[f], p, st.choice.depth, p.edge_boosted.rounds_grid.back());
    for (int s : held[f])
      want[static_cast<std::size_t>(s)] = edge_log_odds(m, edge_rows(ds, s).x, st.choice.rounds);
  }
  for (std::size_t t = 0; t < fold.train.size(); ++t)
    EXPECT_EQ(st.train[t], want[static_cast<std::size_t>(fold.train[t])]) << fold.train[t];
  // Test scenes: the trees refitted on all training scenes at the chosen depth and rounds.
  const BoostedTrees full =
      fit_boosted_edge_model(ds, fold.train, p, st.choice.depth, st.choice.rounds);
  for (std::size_t t = 0; t < fold.test.size(); ++t)
    EXPECT_EQ(st.test[t], edge_log_odds(full, edge_rows(ds, fold.test[t]).x));
  // The dataset: the binned log-odds (thresholds from the training scenes' out-of-fold values)
  // inserted after the 4 associative columns; every other column kept in order.
  std::vector<Eigen::MatrixXd> cols;
  for (const auto& z : st.train) cols.emplace_back(z);
  std::vector<const Eigen::MatrixXd*> ptrs;
  for (const auto& c : cols) ptrs.push_back(&c);
  const Binning binning = fit_binning(ptrs, ds.bins_per_feature);
  FoldReport fr;
  const SegmentDataset out = stack_edge_scores(ds, ds, fold, p, &fr);
  EXPECT_EQ(fr.edge_depth, st.choice.depth);
  EXPECT_EQ(fr.edge_rounds, st.choice.rounds);
  EXPECT_EQ(fr.edge_scores.size(), 4u);
  EXPECT_GT(fr.edge_prior_log_loss, 0.0);
  for (std::size_t t = 0; t < fold.test.size(); ++t) {
    const int s = fold.test[t];
    const Eigen::MatrixXd& e = edges_of(out, s);
    ASSERT_EQ(e.cols(), edges_of(ds, s).cols() + 4);
    EXPECT_EQ(e.leftCols(4), edges_of(ds, s).leftCols(4));
    EXPECT_EQ(e.middleCols(4, 4), apply_binning(binning, Eigen::MatrixXd(st.test[t])));
    EXPECT_EQ(e.rightCols(4), edges_of(ds, s).rightCols(4));
  }
  // The non-associative block: the same indicators after every column instead.
  ExperimentParams q = p;
  q.stack_edge_block = "non_associative";
  const SegmentDataset na = stack_edge_scores(ds, ds, fold, q);
  for (int s : fold.train) {
    EXPECT_EQ(edges_of(na, s).leftCols(8), edges_of(ds, s));
    EXPECT_EQ(edges_of(na, s).rightCols(4), edges_of(out, s).middleCols(4, 4));
  }
  EXPECT_EQ(edge_stacked_params(ds, p).assoc_edge_columns, 8);
  EXPECT_EQ(edge_stacked_params(ds, q).assoc_edge_columns, 4);
}

TEST(EdgeStacking, TestScenesTouchNoTrainingColumnOrSelection) {
  const SegmentDataset ds = testing::stacking_dataset();
  const ExperimentParams p = edge_params(false);
  const Fold fold = make_folds(ds, 4)[0];
  ASSERT_EQ(fold.test.size(), 2u);
  SegmentDataset changed = ds;
  perturb(changed, {fold.test[0]}, true);
  FoldReport ra, rb;
  const SegmentDataset a = stack_edge_scores(ds, ds, fold, p, &ra);
  const SegmentDataset b = stack_edge_scores(changed, changed, fold, p, &rb);
  for (int s : fold.train) EXPECT_EQ(edges_of(a, s), edges_of(b, s)) << s;
  EXPECT_EQ(edges_of(a, fold.test[1]), edges_of(b, fold.test[1]));
  EXPECT_EQ(ra.edge_scores, rb.edge_scores);
  EXPECT_EQ(ra.edge_depth, rb.edge_depth);
  // The perturbation reaches the perturbed scene's own scores.
  const EdgeStackedScores sa = stacked_edge_scores(ds, fold.train, fold.test, p);
  const EdgeStackedScores sb = stacked_edge_scores(changed, fold.train, fold.test, p);
  EXPECT_NE(sa.test[0], sb.test[0]);
  EXPECT_EQ(sa.test[1], sb.test[1]);
  // Relabelling every test scene changes nothing at all.
  SegmentDataset relabelled = ds;
  perturb(relabelled, fold.test, false);
  const SegmentDataset c = stack_edge_scores(relabelled, relabelled, fold, p);
  for (std::size_t s = 0; s < ds.scenes.size(); ++s)
    EXPECT_EQ(edges_of(a, static_cast<int>(s)), edges_of(c, static_cast<int>(s)));
  // Relabelling one training scene changes other training scenes' columns (they are scored by
  // trees that saw it), never its own out-of-fold scores.
  SegmentDataset train_changed = ds;
  perturb(train_changed, {fold.train[0]}, false);
  const EdgeStackChoice choice{ra.edge_depth, ra.edge_rounds};
  const EdgeStackedScores sf = stacked_edge_scores(ds, fold.train, fold.test, p, &choice);
  const EdgeStackedScores sc =
      stacked_edge_scores(train_changed, fold.train, fold.test, p, &choice);
  EXPECT_EQ(sc.train[0], sf.train[0]);
  bool others = false;
  for (std::size_t t = 1; t < fold.train.size(); ++t) others |= sc.train[t] != sf.train[t];
  EXPECT_TRUE(others);
  // Nested inner splits: the split's test scenes and the outer test scenes touch none of the
  // split's training columns; the outer test scenes touch nothing of the split at all.
  for (const Fold& split : inner_splits(fold.train, p.inner_folds, 1)) {
    ASSERT_GE(split.test.size(), 2u);
    SegmentDataset inner = ds;
    perturb(inner, {split.test[0]}, true);
    perturb(inner, fold.test, true);
    SegmentDataset outer_only = ds;
    perturb(outer_only, fold.test, true);
    const SegmentDataset x = stack_edge_scores(ds, ds, split, p, nullptr, &choice);
    const SegmentDataset y = stack_edge_scores(inner, inner, split, p, nullptr, &choice);
    const SegmentDataset z = stack_edge_scores(outer_only, outer_only, split, p, nullptr, &choice);
    for (int s : split.train) EXPECT_EQ(edges_of(x, s), edges_of(y, s));
    for (std::size_t t = 1; t < split.test.size(); ++t)
      EXPECT_EQ(edges_of(x, split.test[t]), edges_of(y, split.test[t]));
    for (int s : split.train) EXPECT_EQ(edges_of(x, s), edges_of(z, s));
    for (int s : split.test) EXPECT_EQ(edges_of(x, s), edges_of(z, s));
    // The outer test scenes are in neither part of the split: every edge of theirs gets the same
    // (prior) inserted columns, right after the 4 associative ones.
    const int bins = ds.bins_per_feature;
    for (int s : fold.test) {
      const Eigen::MatrixXd& ef = x.scenes[static_cast<std::size_t>(s)].edge_features;
      ASSERT_GT(ef.rows(), 1);
      for (Eigen::Index e = 1; e < ef.rows(); ++e)
        EXPECT_EQ(ef.row(e).segment(4, bins), ef.row(0).segment(4, bins)) << s << " " << e;
    }
    // The split's test columns are the trees refitted on the split's training scenes.
    const EdgeStackedScores st = stacked_edge_scores(ds, split.train, split.test, p, &choice);
    const BoostedTrees full =
        fit_boosted_edge_model(ds, split.train, p, choice.depth, choice.rounds);
    for (std::size_t t = 0; t < split.test.size(); ++t)
      EXPECT_EQ(st.test[t], edge_log_odds(full, edge_rows(ds, split.test[t]).x));
  }
}

TEST(EdgeStacking, ExperimentCSelectionIsNestedAndOuterTestScenesNeverEnter) {
  const SegmentDataset ds = testing::stacking_dataset();
  for (const bool nodes_too : {false, true}) {
    const ExperimentParams p = testing::small_parsimon(edge_params(nodes_too));
    SegmentDataset changed = ds;
    perturb(changed, make_folds(ds, 4)[0].test, true);
    const ExperimentReport a = run_experiment(ds, p), b = run_experiment(changed, p);
    ASSERT_EQ(a.folds.size(), 1u);
    EXPECT_EQ(a.folds[0].c_scores.size(), 2u);
    EXPECT_EQ(a.folds[0].c_scores, b.folds[0].c_scores) << nodes_too;
    EXPECT_EQ(a.folds[0].C, b.folds[0].C);
    EXPECT_EQ(a.folds[0].edge_scores, b.folds[0].edge_scores);
    EXPECT_EQ(a.folds[0].boosted_scores, b.folds[0].boosted_scores);
    EXPECT_GT(a.folds[0].edge_depth, 0);
    EXPECT_EQ(a.folds[0].boosted_depth > 0, nodes_too);
    // Rebuilt by hand: one dataset per inner split, the node columns (when stacked) and the edge
    // columns recomputed from the split's training scenes at the outer fold's choices.
    const Fold fold = make_folds(ds, 4)[0];
    const FoldReport& fr = a.folds[0];
    const StackChoice choice{fr.boosted_depth, fr.boosted_rounds, 0, 0};
    const EdgeStackChoice edge_choice{fr.edge_depth, fr.edge_rounds};
    int calls = 0;
    const Selection sel =
        select_hyperparameters(ds, fold.train, edge_stacked_params(ds, p), [&](const Fold& split) {
          ++calls;
          return stack_edge_scores(
              ds, nodes_too ? stack_boosted_scores(ds, split, p, nullptr, &choice) : ds, split, p,
              nullptr, &edge_choice);
        });
    EXPECT_EQ(calls, p.inner_folds);
    std::vector<std::pair<double, double>> want;
    for (const auto& c : sel.candidates) want.emplace_back(c.C, c.accuracy);
    EXPECT_EQ(a.folds[0].c_scores, want);
  }
}

TEST(EdgeStacking, WithoutTheOptionNothingChanges) {
  const SegmentDataset ds = testing::stacking_dataset();
  const ExperimentParams p = testing::small_parsimon(testing::stacking_params());
  EXPECT_FALSE(p.stack_edge_boosted);
  EXPECT_EQ(p.stack_edge_block, "associative");
  const ExperimentReport a = run_experiment(ds, p);
  ASSERT_EQ(a.folds.size(), 1u);
  EXPECT_EQ(a.folds[0].edge_depth, 0);
  EXPECT_TRUE(a.folds[0].edge_scores.empty());
  // With the option the MRF differs (it has more edge columns): the option is not a no-op.
  ExperimentParams q = p;
  q.stack_edge_boosted = true;
  q.assoc_edge_columns = 4;
  ExperimentParams r = p;
  r.assoc_edge_columns = 4;
  const ExperimentReport with = run_experiment(ds, q), without = run_experiment(ds, r);
  EXPECT_NE(with.folds[0].c_scores, without.folds[0].c_scores);
  // The CLI knows the options.
  int status = 0;
  const std::string out = testing::run_cli("evaluate --help", &status, false);
  EXPECT_NE(out.find("--stack-edge-gbt"), std::string::npos);
  EXPECT_NE(out.find("--stack-edge-block"), std::string::npos);
}

TEST(EdgeStacking, BadCombinationsAreRejected) {
  ExperimentParams p = edge_params(false);
  EXPECT_NO_THROW(check_boosted_options(p));
  p.stack_boosted = true;
  EXPECT_NO_THROW(check_boosted_options(p));
  for (const char* v : {"node_only", "max_class"}) {
    ExperimentParams q = edge_params(false);
    q.variant = v;
    EXPECT_THROW(check_boosted_options(q), InvalidArgument) << v;
  }
  for (const char* v : {"assoc", "nonassoc"}) {
    ExperimentParams q = edge_params(false);
    q.variant = v;
    EXPECT_NO_THROW(check_boosted_options(q)) << v;
  }
  ExperimentParams q = edge_params(true);
  q.stack_test_scores = "committee";
  EXPECT_THROW(check_boosted_options(q), InvalidArgument);
  q = edge_params(false);
  q.label_space = LabelSpace::attributes;
  EXPECT_THROW(check_boosted_options(q), InvalidArgument);
  q = edge_params(false);
  q.stack_edge_block = "nonassociative";
  EXPECT_THROW(check_boosted_options(q), InvalidArgument);
  q = testing::stacking_params();
  q.variant = "parsimon";
  q.stack_edge_block = "non_associative";  // without the option
  EXPECT_THROW(check_boosted_options(q), InvalidArgument);
  q = edge_params(false);
  q.features = "image";  // the edge trees see every raw node feature
  EXPECT_THROW(check_boosted_options(q), InvalidArgument);
  for (const char* v : {"assoc", "nonassoc"}) {  // one edge group: the block would change nothing
    q = edge_params(false);
    q.variant = v;
    q.stack_edge_block = "non_associative";
    EXPECT_THROW(check_boosted_options(q), InvalidArgument) << v;
  }
  q = edge_params(false);
  q.stack_edge_block = "non_associative";
  EXPECT_NO_THROW(check_boosted_options(q));
  q = edge_params(false);
  q.edge_boosted.depth_grid.clear();
  EXPECT_THROW(check_boosted_options(q), InvalidArgument);
  q = edge_params(false);
  q.edge_boosted.rounds_grid = {0};
  EXPECT_THROW(check_boosted_options(q), InvalidArgument);
  q = edge_params(false);
  q.edge_boosted.inner_folds = 1;
  EXPECT_THROW(check_boosted_options(q), InvalidArgument);
  q = edge_params(false);
  q.edge_boosted.trees.learning_rate = 0.0;
  EXPECT_THROW(check_boosted_options(q), InvalidArgument);
  // Edge stacking needs edge features and two training scenes.
  const SegmentDataset ds = testing::stacking_dataset();
  EXPECT_THROW(stacked_edge_scores(ds, {0}, {1}, edge_params(false)), InvalidArgument);
  SegmentDataset no_edges = ds;
  for (auto& sc : no_edges.scenes) sc.edge_features.resize(sc.num_edges(), 0);
  EXPECT_THROW(stacked_edge_scores(no_edges, {0, 1, 2}, {3}, edge_params(false)), InvalidArgument);
  // Binned edge columns that are not a whole number of features: an error, not raw inputs.
  SegmentDataset odd = ds;
  odd.edge_binned = true;
  odd.bins_per_feature = 3;
  ASSERT_NE(odd.scenes[0].edge_features.cols() % 3, 0);
  EXPECT_THROW(edge_rows(odd, 0), InvalidArgument);
  // The CLI rejects them before reading any data.
  int status = 0;
  const std::string home = "../shared/data/cornell/home --folds 4";
  std::string out =
      testing::run_cli("evaluate " + home + " --variant node_only --stack-edge-gbt", &status, true);
  EXPECT_NE(status, 0);
  EXPECT_NE(out.find("needs a variant with edge terms"), std::string::npos) << out;
  out = testing::run_cli(
      "evaluate " + home + " --variant parsimon --stack-edge-gbt --stack-edge-block both", &status,
      true);
  EXPECT_NE(status, 0);
  EXPECT_NE(out.find("stack edge block must be"), std::string::npos) << out;
  out = testing::run_cli("evaluate " + home +
                             " --variant parsimon --stack-gbt --stack-edge-gbt --stack-test-scores "
                             "committee",
                         &status, true);
  EXPECT_NE(status, 0);
  EXPECT_NE(out.find("must be refit"), std::string::npos) << out;
  out = testing::run_cli(
      "train ../shared/data/cornell/home --variant parsimon --stack-edge-gbt --out /tmp/x", &status,
      true);
  EXPECT_NE(status, 0);
  EXPECT_NE(out.find("evaluate options"), std::string::npos) << out;
}

}  // namespace
}  // namespace scenelab
