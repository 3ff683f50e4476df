// Scene bundles: exact round trips (points, per-point arrays, views, images), atomic
// replacement that never leaves half a bundle or touches a foreign folder, and malformed bundles.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "scenelab/core/error.hpp"
#include "scenelab/io/point_cloud.hpp"
#include "scenelab/io/scene_bundle.hpp"
#include "test_util.hpp"

namespace scenelab {
namespace {

namespace fs = std::filesystem;

Scene bundle_scene() {
  Scene s;
  s.kind = "office";
  for (int v = 0; v < 2; ++v) {
    View view;
    view.pose = Eigen::Translation3d(0.1 * v, 1.5, -0.3) *
                Eigen::AngleAxisd(0.3 + v, Eigen::Vector3d(0.2, 1, 0.1).normalized());
    view.intrinsics = {64, 48, 52.5, 53.5, 31.5, 23.5};
    if (v == 0) {
      view.rgb = cv::Mat(48, 64, CV_8UC3);
      for (int r = 0; r < 48; ++r)
        for (int c = 0; c < 64; ++c) view.rgb.at<cv::Vec3b>(r, c) = cv::Vec3b(r * 5, c * 3, 77);
    }
    s.views.push_back(view);
  }
  for (int i = 0; i < 500; ++i) {
    s.xyz.emplace_back(std::sin(i * 0.1f), std::cos(i * 0.07f), 0.01f * i);
    s.rgb.push_back({static_cast<std::uint8_t>(i), static_cast<std::uint8_t>(i * 3),
                     static_cast<std::uint8_t>(255 - i % 256)});
    s.view.push_back(i % 7 == 0 ? kNone : i % 2);
    s.pixel_u.push_back(i % 64);
    s.pixel_v.push_back(i % 48);
    s.label.push_back(i % 5 == 0 ? kNone : i % 17);
    s.instance.push_back(i / 50);
    s.segment.push_back(i / 10);
  }
  s.sensor_origin = {0.1234567891234, -2.5, 1.0 / 3.0};
  return s;
}

void expect_equal(const Scene& a, const Scene& b) {
  EXPECT_EQ(a.kind, b.kind);
  EXPECT_EQ(a.xyz, b.xyz);
  EXPECT_EQ(a.rgb, b.rgb);
  EXPECT_EQ(a.view, b.view);
  EXPECT_EQ(a.pixel_u, b.pixel_u);
  EXPECT_EQ(a.pixel_v, b.pixel_v);
  EXPECT_EQ(a.label, b.label);
  EXPECT_EQ(a.instance, b.instance);
  EXPECT_EQ(a.segment, b.segment);
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  EXPECT_EQ(a.sensor_origin, b.sensor_origin);
  ASSERT_EQ(a.views.size(), b.views.size());
  for (std::size_t v = 0; v < a.views.size(); ++v) {
    EXPECT_EQ(a.views[v].pose.matrix(), b.views[v].pose.matrix()) << "view " << v;
    const Intrinsics &p = a.views[v].intrinsics, &q = b.views[v].intrinsics;
    EXPECT_EQ(std::tie(p.width, p.height, p.fx, p.fy, p.cx, p.cy),
              std::tie(q.width, q.height, q.fx, q.fy, q.cx, q.cy));
    ASSERT_EQ(a.views[v].rgb.empty(), b.views[v].rgb.empty());
    if (!a.views[v].rgb.empty()) {
      EXPECT_EQ(cv::norm(a.views[v].rgb, b.views[v].rgb, cv::NORM_INF), 0.0);
    }
  }
}

std::vector<std::string> folder_entries(const fs::path& p) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(p)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

TEST(SceneBundle, RoundTripIsExact) {
  test::TempDir dir;
  const Scene s = bundle_scene();
  const fs::path b = dir.path() / "scene";
  write_scene_bundle(s, b);
  ASSERT_TRUE(is_scene_bundle(b));
  EXPECT_TRUE(fs::is_regular_file(b / "views" / "0.png"));
  EXPECT_FALSE(fs::exists(b / "views" / "1.png"));
  expect_equal(s, read_scene_bundle(b));
  EXPECT_EQ(folder_entries(dir.path()), std::vector<std::string>{"scene"});  // no temporaries
}

TEST(SceneBundle, OrganizedCloudWithNaNRoundTrips) {
  test::TempDir dir;
  Scene s;
  s.width = 3;
  s.height = 2;
  for (int i = 0; i < 6; ++i) s.xyz.emplace_back(i, 2 * i, 3 * i);
  s.xyz[4] = Eigen::Vector3f::Constant(std::nanf(""));
  write_scene_bundle(s, dir.path() / "b");
  const Scene t = read_scene_bundle(dir.path() / "b");
  EXPECT_EQ(t.width, 3);
  EXPECT_EQ(t.height, 2);
  EXPECT_EQ(t.valid_points(), 5u);
  EXPECT_EQ(t.xyz[5], s.xyz[5]);
  EXPECT_TRUE(t.views.empty());
  EXPECT_FALSE(t.has_rgb());
}

TEST(SceneBundle, ViewsJsonHoldsRowMajorCameraToWorldPose) {
  test::TempDir dir;
  const Scene s = bundle_scene();
  write_scene_bundle(s, dir.path() / "b");
  const auto j = nlohmann::json::parse(test::read_file(dir.path() / "b" / "views.json"));
  EXPECT_EQ(j["format"], kBundleFormat);
  EXPECT_EQ(j["points"], 500);
  EXPECT_EQ(j["kind"], "office");
  ASSERT_EQ(j["views"].size(), 2u);
  const auto& pose = j["views"][1]["pose"];
  EXPECT_DOUBLE_EQ(pose[3].get<double>(), 0.1);   // row 0, column 3: x translation
  EXPECT_DOUBLE_EQ(pose[7].get<double>(), 1.5);   // row 1, column 3
  EXPECT_DOUBLE_EQ(pose[15].get<double>(), 1.0);  // row 3, column 3
  EXPECT_EQ(j["views"][0]["image"], "views/0.png");
  EXPECT_TRUE(j["views"][1]["image"].is_null());
  EXPECT_EQ(j["fields"], (nlohmann::json{"x", "y", "z", "rgb", "view", "u", "v", "label",
                                         "instance", "segment"}));
}

TEST(SceneBundle, OverwriteReplacesTheOldBundleWhole) {
  test::TempDir dir;
  const fs::path b = dir.path() / "b";
  write_scene_bundle(bundle_scene(), b);
  Scene small;
  small.xyz = {{1, 2, 3}};
  write_scene_bundle(small, b);
  const Scene t = read_scene_bundle(b);
  EXPECT_EQ(t.size(), 1u);
  EXPECT_FALSE(fs::exists(b / "views" / "0.png"));  // nothing of the old bundle is left
  EXPECT_EQ(folder_entries(dir.path()), std::vector<std::string>{"b"});
}

TEST(SceneBundle, FailedWriteLeavesTheOldBundle) {
  test::TempDir dir;
  const fs::path b = dir.path() / "b";
  write_scene_bundle(bundle_scene(), b);
  Scene bad = bundle_scene();
  bad.label[3] = 17;  // not an office class
  test::expect_error<InvalidArgument>([&] { write_scene_bundle(bad, b); },
                                      {"point 3", "unknown label id 17"});
  bad = bundle_scene();
  bad.views[0].rgb = cv::Mat(10, 10, CV_8UC3);
  test::expect_error<InvalidArgument>([&] { write_scene_bundle(bad, b); }, {"view 0", "image"});
  expect_equal(bundle_scene(), read_scene_bundle(b));
  EXPECT_EQ(folder_entries(dir.path()), std::vector<std::string>{"b"});
}

TEST(SceneBundle, RefusesToReplaceAForeignFolder) {
  test::TempDir dir;
  fs::create_directories(dir.path() / "mine");
  test::write_file(dir.path() / "mine" / "notes.txt", "keep me");
  test::expect_error<IoError>([&] { write_scene_bundle(bundle_scene(), dir.path() / "mine"); },
                              {"not a scene bundle"});
  EXPECT_EQ(test::read_file(dir.path() / "mine" / "notes.txt"), "keep me");
}

TEST(SceneBundle, RejectsEmptyScene) {
  test::TempDir dir;
  test::expect_error<InvalidArgument>([&] { write_scene_bundle(Scene{}, dir.path() / "b"); },
                                      {"without points"});
  EXPECT_FALSE(fs::exists(dir.path() / "b"));
}

class SceneBundleBad : public ::testing::Test {
 protected:
  void SetUp() override {
    b_ = dir_.path() / "b";
    write_scene_bundle(bundle_scene(), b_);
    j_ = nlohmann::json::parse(test::read_file(b_ / "views.json"));
  }
  void expect_parse_error(const std::string& needle) {
    test::write_file(b_ / "views.json", j_.dump());
    test::expect_error<ParseError>([&] { read_scene_bundle(b_); }, {"views.json", needle});
  }
  test::TempDir dir_;
  fs::path b_;
  nlohmann::json j_;
};

TEST_F(SceneBundleBad, MissingFolder) {
  test::expect_error<IoError>([&] { read_scene_bundle(dir_.path() / "none"); }, {"none"});
}
TEST_F(SceneBundleBad, MissingViewsJson) {
  fs::remove(b_ / "views.json");
  EXPECT_FALSE(is_scene_bundle(b_));
  test::expect_error<IoError>([&] { read_scene_bundle(b_); }, {"views.json", "does not exist"});
}
TEST_F(SceneBundleBad, MissingCloud) {
  fs::remove(b_ / "cloud.pcd");
  test::expect_error<IoError>([&] { read_scene_bundle(b_); }, {"cloud.pcd"});
}
TEST_F(SceneBundleBad, InvalidJson) {
  test::write_file(b_ / "views.json", "{\"format\": ");
  test::expect_error<ParseError>([&] { read_scene_bundle(b_); }, {"views.json", "invalid JSON"});
}
TEST_F(SceneBundleBad, WrongFormat) {
  j_["format"] = "something else";
  expect_parse_error("format");
}
TEST_F(SceneBundleBad, WrongVersion) {
  j_["version"] = 7;
  expect_parse_error("version 7");
}
TEST_F(SceneBundleBad, PointCountDisagrees) {
  j_["points"] = 499;
  expect_parse_error("'points' is 499");
}
TEST_F(SceneBundleBad, FieldsDisagree) {
  j_["fields"].erase(j_["fields"].begin() + 4);
  expect_parse_error("'fields' disagree");
}
TEST_F(SceneBundleBad, PoseNotRigid) {
  j_["views"][1]["pose"][0] = 2.0;
  expect_parse_error("view 1: pose rotation is not orthonormal");
}
TEST_F(SceneBundleBad, PoseLastRow) {
  j_["views"][1]["pose"][12] = 0.5;
  expect_parse_error("last row");
}
TEST_F(SceneBundleBad, PoseTooShort) {
  j_["views"][0]["pose"].erase(0);
  expect_parse_error("16 numbers");
}
TEST_F(SceneBundleBad, NegativeFocalLength) {
  j_["views"][0]["intrinsics"]["fx"] = -1.0;
  expect_parse_error("intrinsics");
}
TEST_F(SceneBundleBad, IntrinsicsMissingMember) {
  j_["views"][0]["intrinsics"].erase("cy");
  expect_parse_error("missing 'cy'");
}
TEST_F(SceneBundleBad, ImageMissing) {
  fs::remove(b_ / "views" / "0.png");
  expect_parse_error("views/0.png is missing");
}
TEST_F(SceneBundleBad, ImageCorrupt) {
  test::write_file(b_ / "views" / "0.png", "not a png");
  expect_parse_error("cannot be decoded");
}
TEST_F(SceneBundleBad, ImageLeavesBundle) {
  j_["views"][0]["image"] = "../../etc/passwd";
  expect_parse_error("leaves the bundle");
}
TEST_F(SceneBundleBad, ImageSizeDisagreesWithIntrinsics) {
  j_["views"][0]["intrinsics"]["width"] = 32;
  j_["views"][1]["intrinsics"]["width"] = 32;
  expect_parse_error("image must be CV_8UC3 of 32x48");
}
TEST_F(SceneBundleBad, ViewIndexOutOfRange) {
  j_["views"].erase(1);
  expect_parse_error("names view 1 of 1");
}
TEST_F(SceneBundleBad, PixelOutsideView) {
  j_["views"][0]["intrinsics"]["height"] = 10;
  cv::Mat small(10, 64, CV_8UC3, cv::Scalar(1, 2, 3));
  // keep the image consistent so that the pixel check is what fails
  ASSERT_TRUE(cv::imwrite((b_ / "views" / "0.png").string(), small));
  expect_parse_error("pixel v");
}
TEST_F(SceneBundleBad, UnknownLabelId) {
  Scene s = bundle_scene();
  s.kind = "";
  s.label[9] = 40;  // fine without a label set ...
  write_scene_bundle(s, b_);
  j_ = nlohmann::json::parse(test::read_file(b_ / "views.json"));
  j_["kind"] = "home";  // ... but not as a home scene
  expect_parse_error("unknown label id 40");
}
TEST_F(SceneBundleBad, TruncatedCloud) {
  const std::string bytes = test::read_file(b_ / "cloud.pcd");
  test::write_file(b_ / "cloud.pcd", bytes.substr(0, bytes.size() / 2));
  test::expect_error<ParseError>([&] { read_scene_bundle(b_); }, {"cloud.pcd", "truncated"});
}

}  // namespace
}  // namespace scenelab
