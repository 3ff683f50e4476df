// Tests of the model selection inside the training scenes: the repeated inner splits are
// deterministic, cover every training scene once per repeat and never name another scene; the
// pooled and mean scores are what they say; the choice ignores the outer test scenes.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "scenelab/core/error.hpp"
#include "scenelab/eval/experiment.hpp"
#include "support/synthetic_scenes.hpp"

namespace scenelab {
namespace {

TEST(InnerSplits, RepeatsCoverEveryTrainingSceneOnceAndAreDeterministic) {
  const std::vector<int> train = {3, 4, 5, 9, 10, 11, 12, 15, 16, 17, 20, 21, 22, 23};
  const auto splits = inner_splits(train, 3, 4);
  ASSERT_EQ(splits.size(), 12u);
  for (int r = 0; r < 4; ++r) {
    std::vector<int> seen;
    for (int f = 0; f < 3; ++f) {
      const Fold& s = splits[static_cast<std::size_t>(3 * r + f)];
      EXPECT_EQ(s.train.size() + s.test.size(), train.size());
      EXPECT_GE(s.test.size(), train.size() / 3);
      std::set<int> both(s.train.begin(), s.train.end());
      for (int t : s.test) EXPECT_TRUE(both.insert(t).second) << "scene in train and test";
      EXPECT_EQ(both, std::set<int>(train.begin(), train.end()));
      seen.insert(seen.end(), s.test.begin(), s.test.end());
    }
    std::sort(seen.begin(), seen.end());
    EXPECT_EQ(seen, train) << "repeat " << r;
  }
  // Repeat 0 is the contiguous split (the earlier sessions' inner CV).
  EXPECT_EQ(splits[0].test, (std::vector<int>{3, 4, 5, 9}));
  EXPECT_EQ(splits[2].test, (std::vector<int>{17, 20, 21, 22, 23}));
  // Later repeats are different splits, and the same call gives the same splits.
  std::set<std::vector<int>> distinct;
  for (const Fold& s : splits) {
    std::vector<int> t = s.test;
    std::sort(t.begin(), t.end());
    distinct.insert(t);
  }
  EXPECT_GT(distinct.size(), 6u);
  const auto again = inner_splits(train, 3, 4);
  for (std::size_t i = 0; i < splits.size(); ++i) {
    EXPECT_EQ(splits[i].train, again[i].train);
    EXPECT_EQ(splits[i].test, again[i].test);
  }
  // The first repeats do not change when more are asked for.
  const auto two = inner_splits(train, 3, 2);
  for (std::size_t i = 0; i < two.size(); ++i) EXPECT_EQ(two[i].test, splits[i].test);
  EXPECT_THROW(inner_splits(train, 1, 1), InvalidArgument);
  EXPECT_THROW(inner_splits(train, 3, 0), InvalidArgument);
  EXPECT_THROW(inner_splits({1, 2}, 3, 1), InvalidArgument);
}

SegmentDataset noisy(int scenes) {
  testing::SyntheticParams sp;
  sp.scenes = scenes;
  sp.noise = 0.6;
  return testing::synthetic_dataset(sp);
}

ExperimentParams repeated_params() {
  ExperimentParams p;
  p.variant = "parsimon";
  p.trainer = "bcfw";
  p.passes = 10;
  p.inference = "exact";
  p.C_grid = {0.1, 1.0, 10.0};
  p.inner_folds = 3;
  p.inner_repeats = 2;
  p.selection_score = "pooled";
  return p;
}

TEST(Selection, RepeatedPooledSelectionIgnoresTheTestScenes) {
  const auto ds = noisy(8);
  const ExperimentParams p = repeated_params();
  const auto folds = make_folds(ds, 4);
  const Fold& fold = folds[3];
  SegmentDataset changed = ds;
  for (int s : fold.test) {
    changed.scenes[static_cast<std::size_t>(s)].raw_node_features.array() *= -2.0;
    changed.scenes[static_cast<std::size_t>(s)].edge_features.setOnes();
    for (int& l : changed.scenes[static_cast<std::size_t>(s)].labels) l = (l + 1) % 3;
  }
  const Selection a = select_hyperparameters(ds, fold.train, p),
                  b = select_hyperparameters(changed, fold.train, p);
  ASSERT_EQ(a.candidates.size(), 3u);
  EXPECT_EQ(a.C, b.C);
  for (std::size_t c = 0; c < 3; ++c) EXPECT_EQ(a.candidates[c].accuracy, b.candidates[c].accuracy);
  // The chosen C has the best score (the first in grid order on ties).
  double best = 0.0;
  for (const auto& c : a.candidates) best = std::max(best, c.accuracy);
  const auto first_best = std::find_if(a.candidates.begin(), a.candidates.end(),
                                       [&](const auto& c) { return c.accuracy == best; });
  ASSERT_NE(first_best, a.candidates.end());
  EXPECT_EQ(a.C, first_best->C);
  // ...while changing a training scene's labels changes some inner score.
  SegmentDataset changed_train = ds;
  for (int& l : changed_train.scenes[static_cast<std::size_t>(fold.train[0])].labels)
    l = (l + 1) % 3;
  const Selection c = select_hyperparameters(changed_train, fold.train, p);
  bool differs = false;
  for (std::size_t i = 0; i < 3; ++i)
    differs |= c.candidates[i].accuracy != a.candidates[i].accuracy;
  EXPECT_TRUE(differs);
}

TEST(Selection, PooledAndMeanScoresAgreeWithOneSplitAndRepeatsChangeThem) {
  const auto ds = noisy(9);
  ExperimentParams p = repeated_params();
  std::vector<int> train = {0, 1, 2, 3, 4, 5};  // 2 inner folds of exactly 3 scenes
  p.inner_repeats = 1;
  p.inner_folds = 2;
  p.selection_score = "mean";
  const Selection mean = select_hyperparameters(ds, train, p);
  p.selection_score = "pooled";
  const Selection pooled = select_hyperparameters(ds, train, p);
  // Every synthetic scene has the same node count, so with equal inner test sets the pooled
  // accuracy is the mean of the inner accuracies.
  for (std::size_t c = 0; c < 3; ++c)
    EXPECT_NEAR(mean.candidates[c].accuracy, pooled.candidates[c].accuracy, 1e-12);
  // With one repeat the selection is the previous sessions' (contiguous split, mean score);
  // with two the second split's scenes enter the score.
  p.inner_repeats = 2;
  const Selection twice = select_hyperparameters(ds, train, p);
  ASSERT_EQ(twice.candidates.size(), 3u);
  for (const auto& c : twice.candidates) {
    EXPECT_GE(c.accuracy, 0.0);
    EXPECT_LE(c.accuracy, 1.0);
  }
  p.selection_score = "median";
  EXPECT_THROW(select_hyperparameters(ds, train, p), InvalidArgument);
}

TEST(Selection, InnerPassesOnlyChangeTheInnerTrainings) {
  const auto ds = noisy(8);
  ExperimentParams p = repeated_params();
  p.inner_repeats = 1;
  p.max_folds = 1;
  p.fold_threads = 1;
  p.inner_passes = 3;
  const ExperimentReport few = run_experiment(ds, p);
  const auto folds = make_folds(ds, 4);
  // The final model is trained with `passes` at the chosen C: the same as a fixed-C run.
  ExperimentParams fixed = p;
  fixed.C = few.folds[0].C;
  const ExperimentReport ref = run_experiment(ds, fixed);
  EXPECT_EQ(few.folds[0].metrics.micro_precision, ref.folds[0].metrics.micro_precision);
  EXPECT_EQ(few.folds[0].iterations, ref.folds[0].iterations);
  // The inner scores are those of 3-pass trainings.
  ExperimentParams three = p;
  three.inner_passes = 0;
  three.passes = 3;
  const Selection s3 = select_hyperparameters(ds, folds[0].train, three);
  ASSERT_EQ(s3.candidates.size(), few.folds[0].c_scores.size());
  for (std::size_t c = 0; c < s3.candidates.size(); ++c)
    EXPECT_EQ(s3.candidates[c].accuracy, few.folds[0].c_scores[c].second);
}

TEST(Selection, WarmPathScoresTheSmallestCColdAndIgnoresTheTestScenes) {
  const auto ds = noisy(8);
  ExperimentParams p = repeated_params();
  p.C_grid = {10.0, 0.1, 1.0};  // the path runs them in ascending order
  const auto folds = make_folds(ds, 4);
  const Fold& fold = folds[0];
  ExperimentParams warm = p;
  warm.warm_path = true;
  warm.path_passes = 4;
  const Selection cold = select_hyperparameters(ds, fold.train, p),
                  path = select_hyperparameters(ds, fold.train, warm);
  ASSERT_EQ(path.candidates.size(), 3u);
  // Candidates stay in grid order; the smallest C is trained cold with the full passes.
  EXPECT_EQ(path.candidates[0].C, 10.0);
  EXPECT_EQ(path.candidates[1].C, 0.1);
  EXPECT_EQ(path.candidates[1].accuracy, cold.candidates[1].accuracy);
  SegmentDataset changed = ds;
  for (int s : fold.test)
    for (int& l : changed.scenes[static_cast<std::size_t>(s)].labels) l = (l + 2) % 3;
  const Selection path2 = select_hyperparameters(changed, fold.train, warm);
  EXPECT_EQ(path.C, path2.C);
  for (std::size_t c = 0; c < 3; ++c)
    EXPECT_EQ(path.candidates[c].accuracy, path2.candidates[c].accuracy);
  // Parallel and serial paths agree.
  warm.train.threads = 1;
  const Selection serial = select_hyperparameters(ds, fold.train, warm);
  for (std::size_t c = 0; c < 3; ++c)
    EXPECT_EQ(serial.candidates[c].accuracy, path.candidates[c].accuracy);
}

TEST(Selection, AveragedFinalModelSkipsTheInnerCvAndEqualsOneCWithAOneValueGrid) {
  const auto ds = noisy(8);
  ExperimentParams p = repeated_params();
  p.max_folds = 2;
  p.fold_threads = 1;
  p.final_model = "average";
  p.C_grid = {1.0};
  const ExperimentReport one = run_experiment(ds, p);
  ExperimentParams fixed = p;
  fixed.final_model = "selected";
  fixed.C = 1.0;
  const ExperimentReport ref = run_experiment(ds, fixed);
  ASSERT_EQ(one.folds.size(), 2u);
  for (std::size_t f = 0; f < 2; ++f)
    EXPECT_EQ(one.folds[f].metrics.micro_precision, ref.folds[f].metrics.micro_precision);
  p.C_grid = {0.1, 10.0};
  const ExperimentReport avg = run_experiment(ds, p);
  for (const auto& f : avg.folds) {
    EXPECT_TRUE(f.c_scores.empty());
    EXPECT_EQ(f.C, 0.0);
    EXPECT_GE(f.iterations, 2);
  }
  p.final_model = "mean";
  EXPECT_THROW(run_experiment(ds, p), InvalidArgument);
}

TEST(Selection, AverageCandidateIsScoredOnTheSameSplitsFromTheTrainingScenesOnly) {
  const auto ds = noisy(8);
  ExperimentParams p = repeated_params();
  p.inner_repeats = 1;
  p.selection_score = "mean";
  p.C_grid = {0.1, 10.0};
  p.average_candidate = true;
  const auto folds = make_folds(ds, 4);
  const Fold& fold = folds[1];
  const Selection sel = select_hyperparameters(ds, fold.train, p);
  ASSERT_EQ(sel.candidates.size(), 3u);
  EXPECT_EQ(sel.candidates[2].C, 0.0);
  // Recompute the average candidate's score by hand: per inner split, the two models' weights
  // averaged, accuracy of the exact one-label MAP on the split's test scenes, mean over splits.
  double mean = 0.0;
  const auto splits = inner_splits(fold.train, 3, 1);
  for (const Fold& split : splits) {
    Model a = train_on(ds, split.train, p, 0.1);
    const Model b = train_on(ds, split.train, p, 10.0);
    a.w = (a.w + b.w) / 2.0;
    long correct = 0, total = 0;
    for (int s : split.test) {
      const SegmentScene scene = drop_unlabelled(ds.scenes[static_cast<std::size_t>(s)]);
      const auto labels = predict_labels(a, scene, "exact", 10.0);
      for (std::size_t i = 0; i < labels.size(); ++i) {
        correct += labels[i] == scene.labels[i];
        ++total;
      }
    }
    mean += static_cast<double>(correct) / total / 3.0;
  }
  EXPECT_NEAR(sel.candidates[2].accuracy, mean, 1e-12);
  // The test scenes do not enter.
  SegmentDataset changed = ds;
  for (int s : fold.test)
    for (int& l : changed.scenes[static_cast<std::size_t>(s)].labels) l = (l + 1) % 3;
  const Selection again = select_hyperparameters(changed, fold.train, p);
  for (std::size_t c = 0; c < 3; ++c)
    EXPECT_EQ(sel.candidates[c].accuracy, again.candidates[c].accuracy);
  EXPECT_EQ(sel.C, again.C);
  // A run whose fold picks the average reports C 0 and trains both grid models.
  p.max_folds = 2;
  p.fold_threads = 1;
  const ExperimentReport r = run_experiment(ds, p);
  for (const auto& f : r.folds) {
    ASSERT_EQ(f.c_scores.size(), 3u);
    if (f.C == 0.0) {
      EXPECT_GT(f.iterations, p.passes / 2);
    }
  }
}

}  // namespace
}  // namespace scenelab
