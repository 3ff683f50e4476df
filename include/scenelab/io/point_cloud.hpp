// Point clouds from other tools: PCD and PLY files read through PCL's readers into a Scene, and
// PCD writing. PCL stays in src/io/point_cloud.cpp; this header only names scenelab types.
// The checks that PCL leaves out (it prints and returns partial data) are done here first.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "scenelab/core/scene.hpp"

namespace scenelab {

/// A point cloud file with what it held.
struct PointCloudFile {
  Scene scene;
  std::vector<std::string> fields;  ///< every field of the file, in file order (PLY: PCL's names)
  std::string format;  ///< "pcd ascii", "pcd binary", "pcd binary_compressed", "ply ascii", ...
};

/// Reads a .pcd or .ply file (by extension, case-insensitive) into a Scene.
///
/// Fields used: x y z (required; float or double, count 1); rgb (packed 0x00RRGGBB in a float or
/// uint32) or rgba (uint32; alpha dropped), or PLY red/green/blue; label, instance, segment, view,
/// u, v (any integer type, or float with integral values, stored as int32 verbatim: for mOSD
/// frames `label` is the dataset's part label, 0 = invalid). Other fields are listed in
/// `fields` and otherwise ignored. Encodings: PCD ascii / binary / binary_compressed, PLY ascii /
/// binary little or big endian.
///
/// Organization: a cloud with height > 1 is organized (width and height kept, points in row
/// order, NaN points kept in place). A cloud with height 1 is unorganized (Scene::width = height
/// = 0). Sensor origin: the translation of the PCD VIEWPOINT (PLY: PCL's camera element) goes
/// into Scene::sensor_origin; the orientation is not kept (Scene has no field for it).
///
/// Non-finite policy: in an organized cloud a coordinate may be NaN (an invalid pixel); in an
/// unorganized cloud every coordinate must be finite; +-inf is never allowed. Violations are a
/// ParseError naming the point index.
///
/// Throws IoError (missing, unreadable or empty file, unknown extension) or ParseError (file
/// and fault: malformed or unknown header entries, unknown field types or sizes, header and
/// data that disagree, truncated binary data, bad numbers in ASCII data).
PointCloudFile read_point_cloud_file(const std::filesystem::path& path);

/// read_point_cloud_file(path).scene.
Scene read_point_cloud(const std::filesystem::path& path);

enum class PcdEncoding { kAscii, kBinary, kBinaryCompressed };

struct PcdWriteOptions {
  PcdEncoding encoding = PcdEncoding::kBinaryCompressed;
};

/// Writes `scene` as a PCD v0.7 file via PCL's writer: FIELDS x y z (float), then rgb (float,
/// packed 0x00RRGGBB) and view u v label instance segment (int32) for each optional array the
/// scene has. Organized scenes keep WIDTH/HEIGHT; otherwise WIDTH = points, HEIGHT = 1.
/// VIEWPOINT = sensor_origin with identity orientation. Written to a temporary sibling file and
/// renamed over `path`. Throws InvalidArgument for an inconsistent or empty scene, IoError when
/// writing fails.
void write_pcd(const Scene& scene, const std::filesystem::path& path,
               const PcdWriteOptions& options = {});

/// The field names write_pcd writes for `scene`, in order.
std::vector<std::string> pcd_fields_for(const Scene& scene);

}  // namespace scenelab
