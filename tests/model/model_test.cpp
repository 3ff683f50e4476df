// Tests of the MRF model: weight layout per variant, w . Psi(x,y) == f(x,y;w) for integral and
// half-integral y, the energy agreeing with the discriminant, and the model file (round trip,
// corrupted files rejected).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "scenelab/core/error.hpp"
#include "scenelab/inference/qpbo.hpp"
#include "scenelab/model/model.hpp"
#include "scenelab/model/model_file.hpp"
#include "support/synthetic_scenes.hpp"

namespace scenelab {
namespace {

FeatureSpec spec_for(const SegmentDataset& ds) {
  FeatureSpec fs;
  fs.num_raw_node_features = 4;
  fs.bins_per_feature = ds.bins_per_feature;
  fs.node_given_binned = true;
  fs.num_edge_columns = static_cast<int>(ds.scenes[0].edge_features.cols());
  fs.num_assoc_edge_columns = 4;
  return fs;
}

Model random_model(Variant v, const SegmentDataset& ds, unsigned seed) {
  Model m = make_model(v, LabelSpace::classes, ds.label_set, spec_for(ds), true, 0.7);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (Eigen::Index t = 0; t < m.w.size(); ++t) m.w[t] = u(rng);
  return m;
}

Eigen::MatrixXd random_y(int N, int K, unsigned seed, bool half) {
  std::mt19937 rng(seed);
  Eigen::MatrixXd y(N, K);
  for (int i = 0; i < N; ++i)
    for (int k = 0; k < K; ++k) y(i, k) = half ? 0.5 * (rng() % 3) : static_cast<double>(rng() % 2);
  return y;
}

TEST(Model, LayoutPerVariant) {
  const auto ds = testing::synthetic_dataset({});
  const int K = 3, node_in = 4 * 4 + 1, F = 8;  // 2 raw edge features x 4 bins
  EXPECT_EQ(random_model(Variant::node_only, ds, 1).num_weights(), node_in * K);
  EXPECT_EQ(random_model(Variant::assoc, ds, 1).num_weights(), node_in * K + (F + 1) * K);
  EXPECT_EQ(random_model(Variant::nonassoc, ds, 1).num_weights(), node_in * K + (F + 1) * K * K);
  // parsimon: object-associative pairs over {0,1} plus self loops of 2: 4 + 1 = 5 pairs.
  const Model p = random_model(Variant::parsimon, ds, 1);
  ASSERT_EQ(p.groups.size(), 2u);
  EXPECT_EQ(p.groups[0].pairs.size(), 5u);
  EXPECT_EQ(p.groups[0].clique, CliqueType::object_associative);
  EXPECT_EQ(p.num_weights(), node_in * K + 5 * 5 + 5 * K * K);
  EXPECT_EQ(parse_variant("svm_mrf_parsimon"), Variant::parsimon);
  EXPECT_THROW(parse_variant("crf"), InvalidArgument);
}

TEST(Model, ScoreEqualsWeightsDotPsiIntegral) {
  const auto ds = testing::synthetic_dataset({});
  for (Variant v : {Variant::node_only, Variant::assoc, Variant::nonassoc, Variant::parsimon}) {
    const Model m = random_model(v, ds, 3);
    const PreparedScene sc = prepare_scene(m, ds.scenes[0]);
    const Energy energy = build_energy(m, sc);
    for (unsigned seed = 0; seed < 5; ++seed) {
      const Eigen::MatrixXd y = random_y(sc.num_nodes(), 3, seed, false);
      const double f = discriminant(m, sc, y);
      EXPECT_NEAR(m.w.dot(joint_feature(m, sc, y)), f, 1e-10) << to_string(v);
      EXPECT_NEAR(energy.evaluate(y), f, 1e-10) << to_string(v);
    }
  }
}

TEST(Model, ScoreEqualsWeightsDotPsiHalfIntegral) {
  const auto ds = testing::synthetic_dataset({});
  for (Variant v : {Variant::assoc, Variant::nonassoc, Variant::parsimon}) {
    const Model m = random_model(v, ds, 5);
    const PreparedScene sc = prepare_scene(m, ds.scenes[1]);
    const Energy energy = build_energy(m, sc);
    for (unsigned seed = 0; seed < 5; ++seed) {
      const Eigen::MatrixXd y = random_y(sc.num_nodes(), 3, seed, true);
      const double f = discriminant(m, sc, y);
      EXPECT_NEAR(m.w.dot(joint_feature(m, sc, y, &energy)), f, 1e-10) << to_string(v);
    }
    const Eigen::MatrixXd half = random_y(sc.num_nodes(), 3, 9, true);
    if ((half.array() == 0.5).any()) {
      EXPECT_THROW(joint_feature(m, sc, half), InvalidArgument);
    }
  }
}

TEST(Model, RelaxedValueIsTheRoofDualObjective) {
  // Both directions of every edge are present: the merged linearisation must agree with QPBO's.
  const auto ds = testing::synthetic_dataset({});
  const Model m = random_model(Variant::nonassoc, ds, 12);
  const PreparedScene sc = prepare_scene(m, ds.scenes[3]);
  const Energy energy = build_energy(m, sc);
  for (unsigned seed = 0; seed < 8; ++seed) {
    const Eigen::MatrixXd y = random_y(sc.num_nodes(), 3, seed, true);
    EXPECT_NEAR(relaxed_value(energy, y), roof_dual_objective(energy, y), 1e-10);
  }
  const Labeling q = solve_qpbo(energy);
  EXPECT_NEAR(relaxed_value(energy, q.y), q.stats.bound, 1e-9);
}

TEST(Model, RelaxedZFollowsTheSignOfTheScore) {
  EXPECT_DOUBLE_EQ(relaxed_z(1.0, 0.5, 0.5), 0.5);
  EXPECT_DOUBLE_EQ(relaxed_z(-1.0, 0.5, 0.5), 0.0);
  EXPECT_DOUBLE_EQ(relaxed_z(-1.0, 1.0, 0.5), 0.5);
  EXPECT_DOUBLE_EQ(relaxed_z(2.0, 1.0, 1.0), 1.0);
}

TEST(Model, PrepareSceneRejectsMismatchedColumns) {
  const auto ds = testing::synthetic_dataset({});
  const Model m = random_model(Variant::parsimon, ds, 2);
  SegmentScene bad = ds.scenes[0];
  bad.edge_features = Eigen::MatrixXd::Zero(bad.num_edges(), 3);
  EXPECT_THROW(prepare_scene(m, bad), InvalidArgument);
  bad = ds.scenes[0];
  bad.node_features = Eigen::MatrixXd::Zero(bad.num_nodes(), 5);
  EXPECT_THROW(prepare_scene(m, bad), InvalidArgument);
}

void expect_round_trip(const SegmentDataset& ds, const Binning& binning) {
  FeatureSpec fs = spec_for(ds);
  fs.node_given_binned = false;
  fs.node_binning = binning;
  Model m = make_model(Variant::parsimon, LabelSpace::classes, ds.label_set, fs, true, 0.125);
  std::mt19937 rng(4);
  std::normal_distribution<double> g;
  for (Eigen::Index t = 0; t < m.w.size(); ++t) m.w[t] = g(rng) * 1e-3;
  const auto path = std::filesystem::temp_directory_path() / "scenelab_model_test.model";
  save_model(m, path);
  const Model back = load_model(path);
  EXPECT_EQ(back.variant, m.variant);
  EXPECT_EQ(back.label_set.names, m.label_set.names);
  EXPECT_EQ(back.label_set.objects, m.label_set.objects);
  EXPECT_EQ(back.features.node_binning.thresholds, m.features.node_binning.thresholds);
  EXPECT_EQ(back.edge_scale, m.edge_scale);
  ASSERT_EQ(back.w.size(), m.w.size());
  EXPECT_EQ((back.w - m.w).cwiseAbs().maxCoeff(), 0.0);
  const PreparedScene a = prepare_scene(m, ds.scenes[2]), b = prepare_scene(back, ds.scenes[2]);
  const Eigen::MatrixXd y = random_y(a.num_nodes(), 3, 1, false);
  EXPECT_EQ(discriminant(m, a, y), discriminant(back, b, y));
  EXPECT_EQ(back.features.node_binning.bins_per_feature, binning.bins_per_feature);
  std::filesystem::remove(path);
}

TEST(ModelFile, RoundTripKeepsEverything) {
  const auto ds = testing::synthetic_dataset({});
  const std::vector<const Eigen::MatrixXd*> raw{&ds.scenes[0].raw_node_features};
  expect_round_trip(ds, fit_binning(raw, 10));
  // A multi-resolution binning (merged thresholds of 3 and 10 bins) survives too.
  expect_round_trip(ds, fit_binning(raw, std::vector<int>{3, 10}));
}

TEST(ModelFile, RejectsCorruptedFiles) {
  const auto ds = testing::synthetic_dataset({});
  Model m = random_model(Variant::assoc, ds, 8);
  const std::string text = model_to_text(m);
  EXPECT_NO_THROW(model_from_text(text));
  // A changed digit breaks the checksum.
  std::string flipped = text;
  const auto pos = flipped.find("weights");
  flipped[pos + 12] = flipped[pos + 12] == '1' ? '2' : '1';
  EXPECT_THROW(model_from_text(flipped), ModelError);
  // Truncated.
  EXPECT_THROW(model_from_text(text.substr(0, text.size() / 2)), ModelError);
  EXPECT_THROW(model_from_text(""), ModelError);
  // Another version, with a valid checksum: rejected by version.
  std::string body = text.substr(0, text.rfind("checksum "));
  body.replace(0, body.find('\n'), "scenelab-model 99");
  std::string rewritten = body;
  // Recompute the checksum the way the writer does.
  char buf[32];
  std::snprintf(buf, sizeof buf, "%016llx",
                static_cast<unsigned long long>(detail::fnv1a64(rewritten)));
  rewritten += std::string("checksum ") + buf + "\n";
  try {
    model_from_text(rewritten, "x.model");
    FAIL() << "version 99 accepted";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("version 99"), std::string::npos) << e.what();
  }
  // A missing file is an IoError.
  EXPECT_THROW(load_model("/nonexistent/dir/x.model"), IoError);
}

}  // namespace
}  // namespace scenelab
