// The boosted-tree options of `scenelab evaluate` on the real Cornell office data: one
// node-only fold by the trees through the CLI's JSON, and options that do not fit rejected
// (Slow suite: runs the CLI on the real data, release pass of CI only).
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "support/run_cli.hpp"

namespace {

const std::string kOffice = "../shared/data/cornell/office";

using scenelab::testing::run_cli;

TEST(SlowCornellBoosted, OfficeNodeOnlyFoldByTheTrees) {
  int status = 0;
  const std::string out = run_cli("evaluate " + kOffice +
                                      " --variant node_only --node-model gbt --max-folds 1 "
                                      "--gbt-rounds-grid 50 100 --json",
                                  &status);
  ASSERT_EQ(status, 0) << out;
  const auto j = nlohmann::json::parse(out);
  EXPECT_EQ(j["node_model"], "gbt");
  ASSERT_EQ(j["fold_details"].size(), 1u);
  const auto& b = j["fold_details"][0]["boosted"];
  EXPECT_TRUE(b["depth"] == 2 || b["depth"] == 4);
  EXPECT_TRUE(b["rounds"] == 50 || b["rounds"] == 100);
  EXPECT_EQ(b["inner_cv"].size(), 4u);  // depth {2, 4} x rounds {50, 100}
  // Office fold 1 (6 scenes): far above max_class (about 27) and the image-only figures.
  EXPECT_GT(j["micro_precision"].get<double>(), 65.0);
  EXPECT_LE(j["micro_precision"].get<double>(), 100.0);
}

TEST(SlowCornellBoosted, RejectsOptionsThatDoNotFit) {
  int status = 0;
  for (const char* bad :
       {"--variant parsimon --node-model gbt", "--variant node_only --node-model forest",
        "--variant node_only --stack-gbt-real", "--variant node_only --stack-gbt-only",
        "--variant node_only --node-model gbt --gbt-depth-grid 0",
        "--variant node_only --node-model gbt --gbt-learning-rate 0",
        "--variant node_only --node-model gbt --gbt-inner-folds 1",
        "--variant node_only --stack-gbt --features shape",
        "--variant node_only --node-model gbt --attributes"}) {
    run_cli("evaluate " + kOffice + " --max-folds 1 " + bad, &status);
    EXPECT_NE(status, 0) << bad;
  }
}

}  // namespace
