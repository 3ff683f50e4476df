// PCD/PLY reading on the real Kinect frames, write/read round trips in every encoding, and one
// test per kind of malformed file (written into a temporary folder).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <set>

#include "scenelab/core/error.hpp"
#include "scenelab/io/point_cloud.hpp"
#include "test_util.hpp"

namespace scenelab {
namespace {

namespace fs = std::filesystem;
const fs::path kMosd = "../shared/data/kinect/mosd-learn/learn0.pcd";
const fs::path kTutorial = "../shared/data/kinect/region_growing_rgb_tutorial.pcd";

TEST(PointCloudRead, MosdFrameIsOrganizedWithLabels) {
  const PointCloudFile f = read_point_cloud_file(kMosd);
  const Scene& s = f.scene;
  EXPECT_EQ(f.format, "pcd binary_compressed");
  EXPECT_EQ(f.fields, (std::vector<std::string>{"label", "x", "y", "z", "rgba"}));
  ASSERT_EQ(s.size(), 307200u);
  EXPECT_TRUE(s.organized());
  EXPECT_EQ(s.width, 640);
  EXPECT_EQ(s.height, 480);
  EXPECT_TRUE(s.has_rgb());
  ASSERT_TRUE(s.has_labels());
  // Counted independently of PCL by a small Python LZF decoder over the raw file.
  EXPECT_EQ(s.valid_points(), 182292u);
  // Label 0 marks exactly the invalid (NaN) points in mOSD.
  std::set<int> labels;
  for (std::size_t i = 0; i < s.size(); ++i) {
    labels.insert(s.label[i]);
    EXPECT_EQ(s.label[i] == 0, !s.xyz[i].allFinite()) << "point " << i;
    if (s.label[i] != 0 && !s.xyz[i].allFinite()) break;
  }
  EXPECT_TRUE(labels.count(0));
  EXPECT_TRUE(labels.count(1));
  EXPECT_GE(labels.size(), 3u);
  EXPECT_EQ(s.sensor_origin, Eigen::Vector3d::Zero());
  EXPECT_NO_THROW(s.check_consistent());
}

TEST(PointCloudRead, TutorialCloudHasColour) {
  const Scene s = read_point_cloud(kTutorial);
  EXPECT_EQ(s.size(), 307200u);
  EXPECT_TRUE(s.has_rgb());
  EXPECT_FALSE(s.has_labels());
  EXPECT_GT(s.valid_points(), 200000u);
  // Not all one colour.
  std::set<std::array<std::uint8_t, 3>> colours(s.rgb.begin(), s.rgb.begin() + 100000);
  EXPECT_GT(colours.size(), 100u);
}

Scene small_scene(bool organized) {
  Scene s;
  const int w = 4, h = 3;
  for (int i = 0; i < w * h; ++i) {
    s.xyz.emplace_back(0.1f * i, -0.25f * i, 1.0f + 0.5f * i);
    s.rgb.push_back({static_cast<std::uint8_t>(i * 20), static_cast<std::uint8_t>(255 - i),
                     static_cast<std::uint8_t>(i * 7)});
    s.label.push_back(i % 3 == 0 ? kNone : i % 5);
    s.segment.push_back(i / 2);
  }
  if (organized) {
    s.width = w;
    s.height = h;
    s.xyz[5] = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  }
  s.sensor_origin = {0.5, -1.25, 2.0};
  return s;
}

void expect_same_scene(const Scene& a, const Scene& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!a.xyz[i].allFinite()) {
      EXPECT_FALSE(b.xyz[i].allFinite());
      continue;
    }
    EXPECT_EQ(a.xyz[i], b.xyz[i]) << i;
  }
  EXPECT_EQ(a.rgb, b.rgb);
  EXPECT_EQ(a.label, b.label);
  EXPECT_EQ(a.segment, b.segment);
  EXPECT_EQ(a.view, b.view);
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  EXPECT_EQ(a.sensor_origin, b.sensor_origin);
}

TEST(PointCloudWrite, RoundTripsInEveryEncoding) {
  test::TempDir dir;
  for (bool organized : {false, true})
    for (PcdEncoding e :
         {PcdEncoding::kAscii, PcdEncoding::kBinary, PcdEncoding::kBinaryCompressed}) {
      const Scene s = small_scene(organized);
      const fs::path p = dir.path() / "c.pcd";
      write_pcd(s, p, {e});
      const PointCloudFile f = read_point_cloud_file(p);
      EXPECT_EQ(f.fields, (std::vector<std::string>{"x", "y", "z", "rgb", "label", "segment"}));
      expect_same_scene(s, f.scene);
      EXPECT_FALSE(fs::exists(p.string() + ".tmp"));
    }
}

TEST(PointCloudWrite, RejectsEmptyAndInconsistentScenes) {
  test::TempDir dir;
  test::expect_error<InvalidArgument>([&] { write_pcd(Scene{}, dir.path() / "e.pcd"); }, {"empty"});
  Scene s = small_scene(false);
  s.label.pop_back();
  test::expect_error<InvalidArgument>([&] { write_pcd(s, dir.path() / "e.pcd"); }, {"label"});
  EXPECT_FALSE(fs::exists(dir.path() / "e.pcd"));
}

TEST(PointCloudRead, AsciiPly) {
  test::TempDir dir;
  const fs::path p = dir.path() / "c.ply";
  test::write_file(p,
                   "ply\nformat ascii 1.0\ncomment by hand\nelement vertex 3\nproperty float x\n"
                   "property float y\nproperty float z\nproperty uchar red\nproperty uchar green\n"
                   "property uchar blue\nproperty int label\nend_header\n"
                   "0 0 1 255 0 0 4\n1 0 1 0 255 0 5\n0 1 2.5 0 0 255 -1\n");
  const PointCloudFile f = read_point_cloud_file(p);
  EXPECT_EQ(f.format, "ply ascii");
  ASSERT_EQ(f.scene.size(), 3u);
  EXPECT_FALSE(f.scene.organized());
  EXPECT_EQ(f.scene.xyz[2], Eigen::Vector3f(0, 1, 2.5f));
  ASSERT_TRUE(f.scene.has_rgb());
  EXPECT_EQ(f.scene.rgb[0], (Rgb{255, 0, 0}));
  EXPECT_EQ(f.scene.rgb[2], (Rgb{0, 0, 255}));
  EXPECT_EQ(f.scene.label, (std::vector<std::int32_t>{4, 5, -1}));
}

TEST(PointCloudRead, BinaryPly) {
  test::TempDir dir;
  const fs::path p = dir.path() / "c.PLY";
  std::string bytes =
      "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\n"
      "property float y\nproperty float z\nend_header\n";
  const float v[6] = {1, 2, 3, -4, 5.5f, 6};
  bytes.append(reinterpret_cast<const char*>(v), sizeof v);
  test::write_file(p, bytes);
  const Scene s = read_point_cloud(p);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s.xyz[1], Eigen::Vector3f(-4, 5.5f, 6));
  EXPECT_FALSE(s.has_rgb());
}

// ---- malformed input ------------------------------------------------------------------------

// A PCD header for FIELDS x y z (float) unless told otherwise.
struct Header {
  std::string fields = "x y z", size = "4 4 4", type = "F F F", count = "1 1 1";
  long width = 2, height = 1, points = -1;
  std::string data = "binary";
  std::string text() const {
    std::string h = "# .PCD v0.7\nVERSION 0.7\nFIELDS ";
    h.append(fields).append("\nSIZE ").append(size).append("\nTYPE ").append(type);
    h.append("\nCOUNT ").append(count).append("\nWIDTH ").append(std::to_string(width));
    h.append("\nHEIGHT ").append(std::to_string(height)).append("\nVIEWPOINT 0 0 0 1 0 0 0");
    h.append("\nPOINTS ").append(std::to_string(points < 0 ? width * height : points));
    h.append("\nDATA ").append(data).append("\n");
    return h;
  }
};

std::string floats(const std::vector<float>& v) {
  return std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(float));
}

class PointCloudBad : public ::testing::Test {
 protected:
  template <class E = ParseError>
  void expect(const std::string& bytes, const std::string& needle, const char* name = "bad.pcd") {
    const fs::path p = dir_.path() / name;
    test::write_file(p, bytes);
    test::expect_error<E>([&] { read_point_cloud(p); }, {p.string(), needle});
  }
  test::TempDir dir_;
};

TEST_F(PointCloudBad, ValidBinaryReads) {
  const fs::path p = dir_.path() / "ok.pcd";
  test::write_file(p, Header{}.text() + floats({1, 2, 3, 4, 5, 6}));
  const Scene s = read_point_cloud(p);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s.xyz[1], Eigen::Vector3f(4, 5, 6));
}
TEST_F(PointCloudBad, MissingFile) {
  test::expect_error<IoError>([&] { read_point_cloud(dir_.path() / "none.pcd"); },
                              {"none.pcd", "does not exist"});
}
TEST_F(PointCloudBad, EmptyFile) { expect<IoError>("", "empty"); }
TEST_F(PointCloudBad, UnknownExtension) { expect<IoError>("x", "extension", "cloud.xyz"); }
TEST_F(PointCloudBad, NotAPcd) { expect("hello world\n", "unknown PCD header entry"); }
TEST_F(PointCloudBad, NoDataLine) { expect("VERSION 0.7\nFIELDS x y z\n", "no DATA"); }
TEST_F(PointCloudBad, TruncatedBinary) {
  expect(Header{}.text() + floats({1, 2, 3, 4}), "truncated binary data");
}
TEST_F(PointCloudBad, PointsDisagreeWithWidthHeight) {
  Header h;
  h.points = 3;
  expect(h.text() + floats({1, 2, 3, 4, 5, 6}), "POINTS 3");
}
TEST_F(PointCloudBad, UnknownFieldType) {
  Header h;
  h.type = "F F Q";
  expect(h.text() + floats({1, 2, 3, 4, 5, 6}), "unknown field type Q4");
}
TEST_F(PointCloudBad, UnknownFieldSize) {
  Header h;
  h.size = "4 4 3";
  expect(h.text() + floats({1, 2, 3, 4, 5, 6}), "unknown field type F3");
}
TEST_F(PointCloudBad, SizeListShorterThanFields) {
  Header h;
  h.size = "4 4";
  expect(h.text() + floats({1, 2, 3, 4, 5, 6}), "SIZE/TYPE/COUNT");
}
TEST_F(PointCloudBad, UnknownEncoding) {
  Header h;
  h.data = "zip";
  expect(h.text(), "unknown DATA encoding");
}
TEST_F(PointCloudBad, MissingCoordinate) {
  Header h;
  h.fields = "x y w";
  expect(h.text() + floats({1, 2, 3, 4, 5, 6}), "lacks x, y or z");
}
TEST_F(PointCloudBad, NaNInUnorganizedCloud) {
  expect(Header{}.text() + floats({1, 2, 3, 4, std::nanf(""), 6}), "point 1 has a NaN");
}
TEST_F(PointCloudBad, NaNInOrganizedCloudIsKept) {
  Header h;
  h.width = 1;
  h.height = 2;
  const fs::path p = dir_.path() / "org.pcd";
  test::write_file(p, h.text() + floats({1, 2, 3, 4, std::nanf(""), 6}));
  const Scene s = read_point_cloud(p);
  EXPECT_TRUE(s.organized());
  EXPECT_EQ(s.valid_points(), 1u);
}
TEST_F(PointCloudBad, InfiniteCoordinate) {
  Header h;
  h.width = 1;
  h.height = 2;
  expect(h.text() + floats({1, 2, 3, 4, std::numeric_limits<float>::infinity(), 6}),
         "point 1 has an infinite");
}
TEST_F(PointCloudBad, AsciiWrongValueCount) {
  Header h;
  h.data = "ascii";
  expect(h.text() + "1 2 3\n4 5\n", ":13: point has 2 values");
}
TEST_F(PointCloudBad, AsciiNotANumber) {
  Header h;
  h.data = "ascii";
  expect(h.text() + "1 2 3\n4 five 6\n", "'five' of field 'y'");
}
TEST_F(PointCloudBad, AsciiTruncated) {
  Header h;
  h.data = "ascii";
  expect(h.text() + "1 2 3\n", "truncated ASCII data");
}
TEST_F(PointCloudBad, AsciiTooManyLines) {
  Header h;
  h.data = "ascii";
  expect(h.text() + "1 2 3\n4 5 6\n7 8 9\n", "more data lines");
}
TEST_F(PointCloudBad, LabelNotInteger) {
  Header h;
  h.fields = "x y z label";
  h.size = "4 4 4 4";
  h.type = "F F F F";
  h.count = "1 1 1 1";
  expect(h.text() + floats({1, 2, 3, 0.5f, 4, 5, 6, 1}), "field 'label' of point 0");
}
TEST_F(PointCloudBad, TruncatedCompressed) {
  // A real compressed file cut short.
  const std::string bytes = test::read_file(kMosd);
  expect(bytes.substr(0, bytes.size() / 2), "truncated compressed data");
}
TEST_F(PointCloudBad, CompressedSizeDisagreesWithHeader) {
  std::string bytes = test::read_file(kMosd);
  const auto pos = bytes.find("WIDTH 640");
  ASSERT_NE(pos, std::string::npos);
  bytes.replace(pos, 9, "WIDTH 320");
  const auto pos2 = bytes.find("POINTS 307200");
  bytes.replace(pos2, 13, "POINTS 153600");
  expect(bytes, "compressed block unpacks to");
}
TEST_F(PointCloudBad, CorruptCompressedBlock) {
  std::string bytes = test::read_file(kMosd);
  const auto data = bytes.find("DATA binary_compressed\n") + 23 + 8;
  for (std::size_t i = data; i < data + 2000 && i < bytes.size(); ++i) bytes[i] = '\xff';
  expect(bytes, "could not decode");
}
TEST_F(PointCloudBad, PlyUnknownPropertyType) {
  expect(
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
      "property quad z\nend_header\n1 2 3\n",
      "unknown PLY property type 'quad'", "bad.ply");
}
TEST_F(PointCloudBad, PlyTruncatedBinary) {
  expect(
      "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\n"
      "property float y\nproperty float z\nend_header\n" +
          floats({1, 2, 3, 4}),
      "truncated binary data", "bad.ply");
}
TEST_F(PointCloudBad, PlyTruncatedAscii) {
  expect(
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nend_header\n1 2 3\n",
      "truncated ASCII data", "bad.ply");
}
TEST_F(PointCloudBad, PlyWithoutCoordinates) {
  expect(
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
      "end_header\n1 2\n",
      "no 'z' property", "bad.ply");
}
TEST_F(PointCloudBad, PlyWithFacesReadsVertices) {
  const fs::path p = dir_.path() / "mesh.ply";
  test::write_file(p,
                   "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
                   "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                   "end_header\n1 2 3\n4 5 6\n2 0 1\n");
  EXPECT_EQ(read_point_cloud(p).size(), 2u);
}
TEST_F(PointCloudBad, PlyFaceDisagreesWithItsCount) {
  expect(
      "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
      "end_header\n1 2 3\n4 5 6\n3 0 1\n",
      "PCL could not read", "bad.ply");
}
TEST_F(PointCloudBad, HugeDimensions) {
  Header h;
  h.width = 4000000000L;
  expect(h.text(), "WIDTH");
}
TEST_F(PointCloudBad, PlyColourOutOfRange) {
  expect(
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
      "property float z\nproperty short red\nproperty short green\nproperty short blue\n"
      "end_header\n1 2 3 300 0 0\n",
      "colour property 'red' has type short", "bad.ply");
}
TEST_F(PointCloudBad, PlyValueOutOfItsTypeRange) {
  expect(
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
      "property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
      "end_header\n1 2 3 256 0 0\n",
      "value '256' of property 'red' is not a uchar", "bad.ply");
}
TEST_F(PointCloudBad, PlyNotAPly) { expect("plx\n", "not a PLY file", "bad.ply"); }

}  // namespace
}  // namespace scenelab
