// Scene bundles: scenelab's own on-disk form of a Scene, a folder holding the fused cloud
// (cloud.pcd), the views and metadata (views.json) and each view's RGB image (views/<i>.png).
// Written atomically (temporary sibling folder, then renamed over). Layout: docs/io.md.
#pragma once

#include <filesystem>

#include "scenelab/core/scene.hpp"

namespace scenelab {

/// File names inside a bundle.
inline constexpr const char* kBundleCloud = "cloud.pcd";
inline constexpr const char* kBundleViews = "views.json";
inline constexpr const char* kBundleFormat = "scenelab scene bundle";
inline constexpr int kBundleVersion = 1;

/// True when `path` is a folder holding cloud.pcd and views.json (the content is checked by
/// read_scene_bundle).
bool is_scene_bundle(const std::filesystem::path& path);

/// Reads a bundle. cloud.pcd gives the points and per-point arrays (x y z, rgb, view, u, v,
/// label, instance, segment: each present or absent as a whole) and the organization;
/// views.json gives the kind, the sensor origin (authoritative over the PCD VIEWPOINT, which is
/// float), the views (pose: 16 numbers, row-major 4x4 camera-to-world; intrinsics; image file or
/// null) and, as cross-checks, the point count, width/height and field list.
///
/// Checked, as ParseError naming the file: JSON syntax, format name and version, a point count,
/// organization or field list that disagrees with cloud.pcd, a pose whose last row is not
/// 0 0 0 1 or whose rotation is not orthonormal (1e-6), non-positive intrinsics, an image
/// missing, undecodable or of a size other than its intrinsics, an image path leaving the
/// bundle, a view index out of range, a pixel (u, v) outside its view, a label outside -1..K-1
/// when kind is a built-in label set (K = 17), instance or segment ids below -1. Plus every
/// check of read_point_cloud on cloud.pcd. IoError when the folder or a file is missing.
Scene read_scene_bundle(const std::filesystem::path& path);

/// Writes `scene` as a bundle at `path`. The bundle is written into a temporary sibling folder
/// and then renamed over `path` (an atomic exchange where the file system supports it), so a
/// reader sees the old bundle or the new one, never a half-written one; on any failure the
/// temporary folder is removed and `path` is untouched. An existing `path` must be a scene
/// bundle or an empty folder (anything else is refused with IoError, to never delete a user's
/// folder). The scene must pass the same checks as read_scene_bundle (InvalidArgument
/// otherwise) and have at least one point; view images must be CV_8UC3 of intrinsics size.
void write_scene_bundle(const Scene& scene, const std::filesystem::path& path);

}  // namespace scenelab
