// `scenelab segment` through the real binary: a real mOSD frame to a PCD with a segment field and
// to a bundle, a bundle round trip, and typed one-line errors for all-NaN and empty clouds.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <tuple>
#include <utility>

#include "io/test_util.hpp"
#include "scenelab/io/point_cloud.hpp"
#include "scenelab/io/scene_bundle.hpp"
#include "scenelab/segmentation/segmentation.hpp"
#include "segmentation/synthetic_scene.hpp"

namespace scenelab {
namespace {

namespace fs = std::filesystem;

struct CliResult {
  int code = -1;
  std::string out, err;
};

CliResult run_cli(const std::string& args) {
  test::TempDir dir;
  const fs::path out = dir.path() / "out", err = dir.path() / "err";
  const std::string cmd = std::string("'") + SCENELAB_CLI + "' " + args + " >'" + out.string() +
                          "' 2>'" + err.string() + "'";
  const int status = std::system(cmd.c_str());
  CliResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = test::read_file(out);
  r.err = test::read_file(err);
  return r;
}

const char* kFrame = "../shared/data/kinect/mosd-learn/learn0.pcd";

TEST(CliSegment, RealFrameToPcdWithSegmentField) {
  test::TempDir dir;
  const fs::path out = dir.path() / "seg.pcd";
  const CliResult r =
      run_cli(std::string("segment ") + kFrame + " --out '" + out.string() + "' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"points", "valid_points", "segments", "edges", "seconds"})
    EXPECT_TRUE(j.contains(key)) << key;
  const Scene in = read_point_cloud(kFrame);
  EXPECT_EQ(j["points"], in.size());
  EXPECT_EQ(j["valid_points"], in.valid_points());
  EXPECT_GT(j["segments"].get<int>(), 1);
  EXPECT_EQ(j["edges"].get<int>() % 2, 0);  // both directions
  EXPECT_GT(j["seconds"].get<double>(), 0.0);
  const Scene back = read_point_cloud(out);
  ASSERT_TRUE(back.has_segments());
  ASSERT_EQ(back.size(), in.size());
  EXPECT_EQ(back.width, 640);
  int max_id = -1;
  for (std::size_t p = 0; p < back.size(); ++p) {
    EXPECT_EQ(back.segment[p] == kNone, !in.xyz[p].allFinite()) << "point " << p;
    max_id = std::max(max_id, back.segment[p]);
  }
  EXPECT_EQ(max_id + 1, j["segments"].get<int>());
}

TEST(CliSegment, BundleInBundleOut) {
  test::TempDir dir;
  Scene s = testing::render_frame(testing::room_boxes(),
                                  testing::look_at({1.2, 1.5, 1.8}, {-0.3, 0.6, -1.5}), 160, 120);
  s.label.clear();  // not a built-in label set's ids
  s.kind = "home";
  write_scene_bundle(s, dir.path() / "in");
  const CliResult r = run_cli("segment '" + (dir.path() / "in").string() + "' --out '" +
                              (dir.path() / "out").string() + "' --json --distance-factor 0.04");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_DOUBLE_EQ(j["context_range"].get<double>(), 0.6);  // home
  const Scene back = read_scene_bundle(dir.path() / "out");
  ASSERT_TRUE(back.has_segments());
  EXPECT_EQ(back.views.size(), 1u);
  EXPECT_EQ(back.size(), s.size());
  // A bundle cannot be flattened into a PCD.
  const CliResult bad = run_cli("segment '" + (dir.path() / "in").string() + "' --out '" +
                                (dir.path() / "x.pcd").string() + "'");
  EXPECT_NE(bad.code, 0);
}

/// A fused two-view room without labels as a scene bundle in `dir`; its path, quoted.
std::string write_fused_room(const test::TempDir& dir) {
  Scene s = testing::fused_room(2, 160, 120, 0.001);
  s.label.clear();
  write_scene_bundle(s, dir.path() / "fused");
  return "'" + (dir.path() / "fused").string() + "'";
}

/// A run that must fail as bad input does: exit code 1, one line on stderr naming `what`, nothing
/// written at `out`.
void expect_one_line_error(const CliResult& r, const std::string& what, const fs::path& out) {
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find(what), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST(CliSegment, MethodChoice) {
  test::TempDir dir;
  const std::string in = write_fused_room(dir);
  // auto: a fused two-view cloud gets the voxel method.
  CliResult r = run_cli("segment " + in + " --out '" + (dir.path() / "a").string() +
                        "' --json --voxel-size 0.04 --voxel-min-segment-size 30");
  ASSERT_EQ(r.code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["method"], "voxels");
  EXPECT_GT(j["voxels"].get<int>(), 0);
  EXPECT_GT(j["segments"].get<int>(), 1);
  r = run_cli("segment " + in + " --out '" + (dir.path() / "b").string() +
              "' --json --method points --distance-factor 0.04");
  ASSERT_EQ(r.code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["method"], "points");
  EXPECT_EQ(j["voxels"].get<int>(), 0);
  // An unknown method is a one-line error naming the option; nothing is written.
  r = run_cli("segment " + in + " --out '" + (dir.path() / "c").string() + "' --method planes");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("--method"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir.path() / "c"));
}

/// The fused room as the CLI tests of the voxel options run it: the input's path, the options
/// they share (4 cm voxels, segments of 30 points; after the quoted output path) and the scene
/// with segment_scene's parameters for those options.
struct VoxelCliRoom {
  std::string in, opts = "' --json --voxel-size 0.04 --voxel-min-segment-size 30";
  Scene fused;
  SegmentationParams prm;
};
VoxelCliRoom voxel_cli_room(const test::TempDir& dir) {
  VoxelCliRoom room;
  room.in = write_fused_room(dir);
  room.fused = read_scene_bundle(dir.path() / "fused");
  room.prm.voxel_size = 0.04;
  room.prm.voxel_min_segment_size = 30;
  return room;
}

TEST(CliSegment, UpSlabEdgeAndBorderPoints) {
  test::TempDir dir;
  auto [in, opts, fused, prm] = voxel_cli_room(dir);
  CliResult r = run_cli("segment " + in + " --out '" + (dir.path() / "a").string() + opts +
                        " --up 0 -1 0 --slab-edge 0 --slab-band 0.1");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_GT(nlohmann::json::parse(r.out)["segments"].get<int>(), 1);
  // A zero up vector and a slab edge or band out of range are one-line errors naming the
  // parameter.
  for (const auto& [bad, name] :
       {std::pair<std::string, std::string>{" --up 0 0 0", "SegmentationParams::up"},
        {" --slab-edge 0.5", "voxel_slab_edge"},
        {" --slab-band 0.5", "voxel_slab_band"},
        {" --border-colour-weight -1", "voxel_border_colour_weight"},
        {" --border-keep 200", "voxel_border_keep"}}) {
    r = run_cli("segment " + in + " --out '" + (dir.path() / "b").string() + opts + bad);
    expect_one_line_error(r, name, dir.path() / "b");
  }
  // The border-point options reach the library: the CLI's labels are segment_scene's with them.
  for (const auto& [flags, on, weight, keep] :
       {std::tuple<std::string, bool, double, double>{" --no-border-points", false, 2.0, 0.5},
        {" --border-colour-weight 0 --border-keep 0", true, 0.0, 0.0}}) {
    r = run_cli("segment " + in + " --out '" + (dir.path() / "d").string() + opts + flags);
    ASSERT_EQ(r.code, 0) << r.err;
    prm.voxel_border_points = on;
    prm.voxel_border_colour_weight = weight;
    prm.voxel_border_keep = keep;
    EXPECT_EQ(read_scene_bundle(dir.path() / "d").segment, segment_scene(fused, prm).segment)
        << flags;
    fs::remove_all(dir.path() / "d");
  }
  // --up takes three numbers.
  r = run_cli("segment " + in + " --out '" + (dir.path() / "c").string() + opts + " --up 0 1");
  EXPECT_NE(r.code, 0);
  EXPECT_FALSE(fs::exists(dir.path() / "c"));
}

TEST(CliSegment, MaxSegments) {
  test::TempDir dir;
  auto [in, opts, fused, prm] = voxel_cli_room(dir);
  const int segments = segment_scene(fused, prm).num_segments;
  ASSERT_GE(segments, 4);
  // A hard cap at half the count: the CLI's labels are segment_scene's with it, and fewer.
  const int cap = segments / 2;
  CliResult r = run_cli("segment " + in + " --out '" + (dir.path() / "a").string() + opts +
                        " --max-segments " + std::to_string(cap) + " --max-segments-risk inf");
  ASSERT_EQ(r.code, 0) << r.err;
  prm.voxel_max_segments = cap;
  prm.voxel_max_segments_risk = std::numeric_limits<double>::infinity();
  const Segmentation capped = segment_scene(fused, prm);
  EXPECT_LE(capped.num_segments, cap);
  EXPECT_EQ(nlohmann::json::parse(r.out)["segments"].get<int>(), capped.num_segments);
  EXPECT_EQ(read_scene_bundle(dir.path() / "a").segment, capped.segment);
  // No join by risk (limit 0): the last resort (the default) still meets the cap, and with
  // --no-last-resort the cap is missed; the labels are segment_scene's either way.
  prm.voxel_max_segments_risk = 0.0;
  for (const bool last : {true, false}) {
    const fs::path out = dir.path() / (last ? "last" : "none");
    r = run_cli("segment " + in + " --out '" + out.string() + opts + " --max-segments " +
                std::to_string(cap) + " --max-segments-risk 0" + (last ? "" : " --no-last-resort"));
    ASSERT_EQ(r.code, 0) << r.err;
    prm.voxel_max_segments_last_resort = last;
    const Segmentation seg = segment_scene(fused, prm);
    EXPECT_EQ(read_scene_bundle(out).segment, seg.segment) << last;
    EXPECT_EQ(nlohmann::json::parse(r.out)["segments"].get<int>(), seg.num_segments) << last;
    if (last)
      EXPECT_LE(seg.num_segments, cap);
    else
      EXPECT_GT(seg.num_segments, cap);
  }
  for (const auto& [bad, name] :
       {std::pair<std::string, std::string>{" --max-segments -1", "voxel_max_segments"},
        {" --max-segments-risk -0.5", "voxel_max_segments_risk"}}) {
    r = run_cli("segment " + in + " --out '" + (dir.path() / "b").string() + opts + bad);
    expect_one_line_error(r, name, dir.path() / "b");
  }
}

TEST(CliSegment, MinSegmentSizeUnderCap) {
  test::TempDir dir;
  auto [in, opts, fused, prm] = voxel_cli_room(dir);
  // Segments of 10 points under the cap, of 30 otherwise: the CLI's labels and reported size are
  // segment_scene's with them; with the option at 0, the size is 30.
  for (const int under : {10, 0}) {
    const fs::path out = dir.path() / ("a" + std::to_string(under));
    const CliResult r = run_cli("segment " + in + " --out '" + out.string() + opts +
                                " --voxel-min-segment-size-under-cap " + std::to_string(under));
    ASSERT_EQ(r.code, 0) << r.err;
    prm.voxel_min_segment_size_under_cap = under;
    const Segmentation seg = segment_scene(fused, prm);
    EXPECT_EQ(read_scene_bundle(out).segment, seg.segment) << under;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["min_segment_size"].get<int>(), seg.min_segment_size) << under;
    EXPECT_EQ(j["segments"].get<int>(), seg.num_segments) << under;
    EXPECT_EQ(seg.min_segment_size, under == 0 ? 30 : 10) << under;
  }
  const CliResult r = run_cli("segment " + in + " --out '" + (dir.path() / "b").string() + opts +
                              " --voxel-min-segment-size-under-cap -1");
  expect_one_line_error(r, "voxel_min_segment_size_under_cap", dir.path() / "b");
}

TEST(CliSegment, ColourRatio) {
  // A dark grey and a black part of one floor (testing::two_tone_floor) as a plain PCD: one
  // segment without the ratio tests, two with both (the default; either alone gives one).
  test::TempDir dir;
  write_pcd(testing::two_tone_floor({27, 27, 30}, {10, 10, 12}), dir.path() / "floor.pcd");
  const std::string in = "'" + (dir.path() / "floor.pcd").string() + "'";
  const Scene floor = read_point_cloud(dir.path() / "floor.pcd");  // as the CLI reads it
  SegmentationParams prm = SegmentationParams::fused_scene();
  auto labels = [&](double growth, double merges) {
    prm.voxel_colour_ratio = growth;
    prm.voxel_merge_colour_ratio = merges;
    return segment_scene(floor, prm).segment;
  };
  ASSERT_EQ(labels(1.5, 0.0), labels(0.0, 0.0));
  ASSERT_EQ(labels(0.0, 1.5), labels(0.0, 0.0));
  ASSERT_NE(labels(1.5, 1.5), labels(0.0, 0.0));
  // So the option sets both: the CLI's labels are segment_scene's with both at its value.
  for (const char* ratio : {"0", "1.5"}) {
    const fs::path out = dir.path() / (std::string("r") + ratio);
    const CliResult r = run_cli("segment " + in + " --out '" + out.string() +
                                "' --method voxels --colour-ratio " + ratio);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(read_scene_bundle(out).segment, labels(std::stod(ratio), std::stod(ratio))) << ratio;
  }
  // A bad value reaches the library's check (the growth's first): one line, nothing written.
  const CliResult r = run_cli("segment " + in + " --out '" + (dir.path() / "b").string() +
                              "' --method voxels --colour-ratio 0.5");
  expect_one_line_error(r, "voxel_colour_ratio", dir.path() / "b");
}

/// `scene` written to `dir` as a plain PCD: the CLI's labels with `option value` (voxels method)
/// are segment_scene's with `field` at that value, for both values, and the two differ (the
/// option does something on this cloud). `others` are further options for every run, and `prm`
/// the library's parameters that they stand for. Returns the PCD's path, quoted for the command
/// line.
std::string expect_option_reaches_library(
    const test::TempDir& dir, const Scene& scene, const std::string& option,
    double SegmentationParams::*field, const std::pair<std::string, std::string>& values,
    const std::string& others = "", SegmentationParams prm = SegmentationParams::fused_scene()) {
  write_pcd(scene, dir.path() / "in.pcd");
  const std::string in = "'" + (dir.path() / "in.pcd").string() + "'";
  const Scene read = read_point_cloud(dir.path() / "in.pcd");  // as the CLI reads it
  auto labels = [&](const std::string& value) {
    prm.*field = std::stod(value);
    return segment_scene(read, prm).segment;
  };
  EXPECT_NE(labels(values.first), labels(values.second)) << option;
  for (const std::string& value : {values.first, values.second}) {
    const fs::path out = dir.path() / ("out" + value);
    const CliResult r = run_cli("segment " + in + " --out '" + out.string() + "' --method voxels " +
                                others + " " + option + " " + value);
    EXPECT_EQ(r.code, 0) << r.err;
    if (r.code == 0) {
      EXPECT_EQ(read_scene_bundle(out).segment, labels(value)) << option << value;
    }
  }
  return in;
}

TEST(CliSegment, SlabBand) {
  // The unit tests' sofa front (testing::sofa_front): the stepped band changes its labels.
  test::TempDir dir;
  expect_option_reaches_library(dir, testing::sofa_front(0.01f, 0.09f), "--slab-band",
                                &SegmentationParams::voxel_slab_band, {"0", "0.15"});
}

TEST(CliSegment, FrontBand) {
  // The unit tests' table front with no top (testing::table_front): the front band changes its
  // labels.
  test::TempDir dir;
  const std::string in =
      expect_option_reaches_library(dir, testing::table_front(0.006f, 0.04f), "--front-band",
                                    &SegmentationParams::voxel_front_band, {"0", "0.075"});
  const fs::path bad = dir.path() / "bad";
  expect_one_line_error(
      run_cli("segment " + in + " --out '" + bad.string() + "' --method voxels --front-band 0.5"),
      "voxel_front_band", bad);
}

TEST(CliSegment, LegStrip) {
  // The unit tests' drawer front between two leg edges (testing::legged_front): the leg strips
  // change its labels.
  test::TempDir dir;
  const std::string in =
      expect_option_reaches_library(dir, testing::legged_front(0.1f), "--leg-strip",
                                    &SegmentationParams::voxel_leg_strip_drop, {"0", "0.04"});
  const fs::path bad = dir.path() / "bad";
  expect_one_line_error(
      run_cli("segment " + in + " --out '" + bad.string() + "' --method voxels --leg-strip 1"),
      "voxel_leg_strip_drop", bad);
}

TEST(CliSegment, LegRecess) {
  // The drawer front between two leg edges that end with it and stand 5 mm back: the recess rule
  // changes its labels.
  test::TempDir dir;
  const std::string in =
      expect_option_reaches_library(dir, testing::legged_front(0.3f), "--leg-recess",
                                    &SegmentationParams::voxel_leg_strip_recess, {"0", "0.075"});
  const fs::path bad = dir.path() / "bad";
  expect_one_line_error(
      run_cli("segment " + in + " --out '" + bad.string() + "' --method voxels --leg-recess 0.5"),
      "voxel_leg_strip_recess", bad);
}

TEST(CliSegment, ColourSplit) {
  // Two greys 31 apart meeting at a sharp edge (testing::two_tone_floor): the colour split cuts
  // the segment the merge pass joins without its colour jump test.
  test::TempDir dir;
  SegmentationParams no_jump = SegmentationParams::fused_scene();
  no_jump.voxel_merge_colour_jump = 0.0;  // which would keep the two apart in the merge pass
  const std::string in = expect_option_reaches_library(
      dir, testing::two_tone_floor({120, 120, 120}, {138, 138, 138}, 1.0f, 0.0f), "--colour-split",
      &SegmentationParams::voxel_colour_split, {"0", "16"}, "--merge-colour-jump 0", no_jump);
  const fs::path bad = dir.path() / "bad";
  expect_one_line_error(
      run_cli("segment " + in + " --out '" + bad.string() + "' --method voxels --colour-split -1"),
      "voxel_colour_split", bad);
}

TEST(CliSegment, ColourSplitChroma) {
  // A grey and a cream of one brightness, 9 apart in RGB and 7 in chroma, meeting at a sharp
  // edge: only the chroma test cuts the segment the growth makes.
  test::TempDir dir;
  const std::string in = expect_option_reaches_library(
      dir, testing::two_tone_floor({171, 171, 171}, {177, 172, 164}, 1.0f, 0.0f),
      "--colour-split-chroma", &SegmentationParams::voxel_colour_split_chroma, {"0", "5"});
  const fs::path bad = dir.path() / "bad";
  expect_one_line_error(run_cli("segment " + in + " --out '" + bad.string() +
                                "' --method voxels --colour-split-chroma -1"),
                        "voxel_colour_split_chroma", bad);
}

TEST(CliSegment, TextureSplit) {
  // A plain floor with a 24 cm square of writing whose voxels' mean colours are the floor's
  // (testing::written_floor): only the texture cut-out cuts the square out.
  test::TempDir dir;
  const std::string in = expect_option_reaches_library(
      dir, testing::written_floor(testing::written_square(64.0f, 0.18f, 0.42f)), "--texture-split",
      &SegmentationParams::voxel_texture_split, {"0", "25"});
  const fs::path bad = dir.path() / "bad";
  expect_one_line_error(
      run_cli("segment " + in + " --out '" + bad.string() + "' --method voxels --texture-split -1"),
      "voxel_texture_split", bad);
}

TEST(CliSegment, MergeColourJump) {
  // Two greys 31 apart meeting at a sharp edge, with the colour split off (it would cut them
  // again): only the colour jump test keeps the merge pass from joining them.
  test::TempDir dir;
  SegmentationParams no_split = SegmentationParams::fused_scene();
  no_split.voxel_colour_split = 0.0;
  const std::string in = expect_option_reaches_library(
      dir, testing::two_tone_floor({120, 120, 120}, {138, 138, 138}, 1.0f, 0.0f),
      "--merge-colour-jump", &SegmentationParams::voxel_merge_colour_jump, {"0", "0.4"},
      "--colour-split 0", no_split);
  const fs::path bad = dir.path() / "bad";
  expect_one_line_error(run_cli("segment " + in + " --out '" + bad.string() +
                                "' --method voxels --merge-colour-jump -1"),
                        "voxel_merge_colour_jump", bad);
}

TEST(CliSegment, SplitCrease) {
  // Two flat faces at a 20-degree crease (testing::creased_surface): only the crease split cuts
  // the region the growth makes.
  test::TempDir dir;
  const std::string in =
      expect_option_reaches_library(dir, testing::creased_surface(20.0f), "--split-crease",
                                    &SegmentationParams::voxel_split_crease_deg, {"0", "16"});
  const fs::path bad = dir.path() / "bad";
  expect_one_line_error(
      run_cli("segment " + in + " --out '" + bad.string() + "' --method voxels --split-crease 50"),
      "voxel_split_crease_deg", bad);
}

TEST(CliSegment, AllNaNCloudIsATypedError) {
  test::TempDir dir;
  Scene s;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  s.xyz.assign(12, Eigen::Vector3f(nan, nan, nan));
  s.width = 4;
  s.height = 3;
  write_pcd(s, dir.path() / "nan.pcd");
  const CliResult r = run_cli("segment '" + (dir.path() / "nan.pcd").string() + "' --out '" +
                              (dir.path() / "o.pcd").string() + "'");
  expect_one_line_error(r, "finite", dir.path() / "o.pcd");
  EXPECT_EQ(r.out, "");
}

TEST(CliSegment, EmptyCloudIsATypedError) {
  test::TempDir dir;
  test::write_file(dir.path() / "empty.pcd",
                   "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
                   "WIDTH 0\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 0\nDATA ascii\n");
  const CliResult r = run_cli("segment '" + (dir.path() / "empty.pcd").string() + "' --out '" +
                              (dir.path() / "o.pcd").string() + "'");
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(r.out, "");
}

}  // namespace
}  // namespace scenelab
