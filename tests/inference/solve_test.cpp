// The dispatching entry point: names parse, every method agrees with brute force where it is
// exact, and QPBO's labels follow the documented rule of each mode.
#include <gtest/gtest.h>

#include "random_energy.hpp"
#include "scenelab/core/error.hpp"
#include "scenelab/inference/solve.hpp"

namespace scenelab {
namespace {

TEST(Solve, ParsesNamesAndRejectsOthers) {
  EXPECT_EQ(parse_inference_method("qpbo"), InferenceMethod::qpbo);
  EXPECT_EQ(parse_inference_method("mip"), InferenceMethod::mip);
  EXPECT_EQ(parse_inference_method("exact"), InferenceMethod::exact);
  EXPECT_EQ(parse_inference_method("brute_force"), InferenceMethod::brute_force);
  EXPECT_THROW(parse_inference_method("QPBO"), InvalidArgument);
  EXPECT_THROW(parse_inference_method(""), InvalidArgument);
}

TEST(Solve, ExactMethodsAgreeWithBruteForce) {
  for (std::uint64_t seed = 0; seed < 15; ++seed) {
    testing::RandomEnergyParams p;
    p.nodes = 4;
    p.labels = 3;
    p.pairwise_scale = 2.0;
    const Energy e = testing::random_energy(seed, p);
    for (LabelConstraint mode :
         {LabelConstraint::exactly_one, LabelConstraint::at_most_one, LabelConstraint::any}) {
      const double truth = solve(e, InferenceMethod::brute_force, mode).stats.objective;
      EXPECT_NEAR(solve(e, InferenceMethod::mip, mode).stats.objective, truth, 1e-7);
      EXPECT_NEAR(solve(e, InferenceMethod::exact, mode).stats.objective, truth, 1e-7);
      const Labeling q = solve(e, InferenceMethod::qpbo, mode);
      EXPECT_GE(q.stats.bound, truth - 1e-9);
      if (mode == LabelConstraint::at_most_one) {
        EXPECT_EQ(q.label, detection_labels(q));
      } else if (mode == LabelConstraint::exactly_one) {
        EXPECT_EQ(q.label, round_to_one_label(q, e));
      }
    }
  }
}

}  // namespace
}  // namespace scenelab
