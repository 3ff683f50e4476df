// Energy: evaluation of integral and half-integral labelings, and validation of bad input.
#include <gtest/gtest.h>

#include <limits>

#include "scenelab/core/energy.hpp"
#include "scenelab/core/error.hpp"

namespace scenelab {
namespace {

Energy two_node_energy() {
  Energy e(2, 2, {{0, 1}});
  e.unary << 1.0, 0.0, 0.5, 2.0;
  e.pair(0, 0, 1) = 3.0;
  e.pair(0, 1, 1) = -1.0;
  return e;
}

TEST(Energy, EvaluatesLabelsAndIndicatorsAlike) {
  const Energy e = two_node_energy();
  EXPECT_DOUBLE_EQ(e.evaluate(std::vector<int>{0, 1}), 1.0 + 2.0 + 3.0);
  EXPECT_DOUBLE_EQ(e.evaluate(std::vector<int>{1, 1}), 0.0 + 2.0 - 1.0);
  EXPECT_DOUBLE_EQ(e.evaluate(std::vector<int>{-1, 1}), 2.0);
  Eigen::MatrixXd y(2, 2);
  y << 1, 0, 0, 1;
  EXPECT_DOUBLE_EQ(e.evaluate(y), 6.0);
  y << 0.5, 0.5, 0, 1;
  EXPECT_DOUBLE_EQ(e.evaluate(y), 0.5 * 1.0 + 2.0 + 0.5 * 3.0 - 0.5);
}

TEST(Energy, ValidationNamesTheFault) {
  Energy e = two_node_energy();
  std::string reason;
  EXPECT_TRUE(is_valid_energy(e, &reason));
  e.unary(1, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(is_valid_energy(e, &reason));
  EXPECT_NE(reason.find("node 1"), std::string::npos) << reason;
  EXPECT_THROW(validate_energy(e), InvalidArgument);

  e = two_node_energy();
  e.pair(0, 1, 0) = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(is_valid_energy(e, &reason));
  EXPECT_NE(reason.find("edge 0"), std::string::npos) << reason;

  e = two_node_energy();
  e.edges[0] = {0, 5};
  EXPECT_FALSE(is_valid_energy(e, &reason));
  e.edges[0] = {1, 1};
  EXPECT_FALSE(is_valid_energy(e, &reason));
  EXPECT_NE(reason.find("self-loop"), std::string::npos);

  e = two_node_energy();
  e.pairwise.pop_back();
  EXPECT_FALSE(is_valid_energy(e, &reason));
}

TEST(Energy, EmptyEnergyIsValid) {
  Energy e(0, 3, {});
  EXPECT_TRUE(is_valid_energy(e));
  EXPECT_DOUBLE_EQ(e.evaluate(std::vector<int>{}), 0.0);
  Energy no_labels(2, 0, {});
  EXPECT_FALSE(is_valid_energy(no_labels));
}

}  // namespace
}  // namespace scenelab
