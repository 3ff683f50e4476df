// Small synthetic inputs for the segmentation and graph tests (and the benchmarks): axis-aligned
// boxes seen by pinhole cameras (ray cast per pixel, optional depth noise), with the hit box face
// as ground-truth part. Not a simulator: just known geometry to check segments against.
#pragma once

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <random>
#include <vector>

#include "scenelab/core/scene.hpp"

namespace scenelab::testing {

struct Box {
  Eigen::Vector3f lo, hi;
};

/// A room: floor, two walls and a few boxes (a table top on legs, a cabinet, a monitor-like slab).
inline std::vector<Box> room_boxes() {
  return {
      {{-2.5f, -0.05f, -2.5f}, {2.5f, 0.0f, 2.5f}},     // floor (y up in this world)
      {{-2.5f, 0.0f, -2.55f}, {2.5f, 2.6f, -2.5f}},     // back wall
      {{-2.55f, 0.0f, -2.5f}, {-2.5f, 2.6f, 2.5f}},     // left wall
      {{-1.0f, 0.70f, -1.8f}, {0.6f, 0.75f, -1.0f}},    // table top
      {{-0.95f, 0.0f, -1.75f}, {-0.9f, 0.70f, -1.7f}},  // leg
      {{0.5f, 0.0f, -1.1f}, {0.55f, 0.70f, -1.05f}},    // leg
      {{-0.3f, 0.75f, -1.7f}, {0.2f, 1.1f, -1.65f}},    // monitor
      {{1.2f, 0.0f, -2.4f}, {2.0f, 1.2f, -1.8f}},       // cabinet
      {{-2.0f, 0.0f, 0.5f}, {-1.4f, 0.45f, 1.1f}},      // crate
  };
}

/// Ray against box: entry distance and face (0..5: -x,+x,-y,+y,-z,+z), or false.
inline bool hit_box(const Eigen::Vector3f& o, const Eigen::Vector3f& d, const Box& b, float& t_hit,
                    int& face) {
  float t0 = 0.0f, t1 = std::numeric_limits<float>::infinity();
  int f0 = -1;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d[k]) < 1e-12f) {
      if (o[k] < b.lo[k] || o[k] > b.hi[k]) return false;
      continue;
    }
    float ta = (b.lo[k] - o[k]) / d[k], tb = (b.hi[k] - o[k]) / d[k];
    int fa = 2 * k, fb = 2 * k + 1;
    if (ta > tb) {
      std::swap(ta, tb);
      std::swap(fa, fb);
    }
    if (ta > t0) {
      t0 = ta;
      f0 = fa;
    }
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  if (f0 < 0) return false;  // camera inside the box
  t_hit = t0;
  face = f0;
  return true;
}

/// Camera at `eye` looking at `target` (world y up); returns camera-to-world with camera z
/// forward, y down, as scenelab::View::pose.
inline Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitY()).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear().col(0) = x;
  pose.linear().col(1) = y;
  pose.linear().col(2) = z;
  pose.translation() = eye;
  return pose;
}

/// Renders one organized frame (w x h, NaN where nothing is hit within 8 m) into a Scene with
/// one view; label = box * 6 + face. Depth noise sigma = noise * depth^2 along the ray.
inline Scene render_frame(const std::vector<Box>& boxes, const Eigen::Isometry3d& pose, int w,
                          int h, double noise = 0.0, std::uint64_t seed = 1) {
  Scene s;
  s.width = w;
  s.height = h;
  View view;
  view.pose = pose;
  view.intrinsics.width = w;
  view.intrinsics.height = h;
  view.intrinsics.fx = view.intrinsics.fy = 525.0 * w / 640.0;
  view.intrinsics.cx = (w - 1) / 2.0;
  view.intrinsics.cy = (h - 1) / 2.0;
  s.views.push_back(view);
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> gauss(0.0f, 1.0f);
  const Eigen::Vector3f o = pose.translation().cast<float>();
  const Eigen::Matrix3f r = pose.linear().cast<float>();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const Eigen::Vector3f dc(
          (u - static_cast<float>(view.intrinsics.cx)) / static_cast<float>(view.intrinsics.fx),
          (v - static_cast<float>(view.intrinsics.cy)) / static_cast<float>(view.intrinsics.fy),
          1.0f);
      const Eigen::Vector3f d = r * dc;
      float best = 8.0f * d.norm();
      int best_label = kNone;
      for (std::size_t b = 0; b < boxes.size(); ++b) {
        float t;
        int face;
        if (hit_box(o, d, boxes[b], t, face) && t < best) {
          best = t;
          best_label = static_cast<int>(b) * 6 + face;
        }
      }
      Eigen::Vector3f p(nan, nan, nan);
      if (best_label != kNone) {
        float t = best;
        if (noise > 0.0) {
          const float z = t;  // depth along the optical axis (dc.z() == 1)
          t += static_cast<float>(noise) * z * z * gauss(rng);
        }
        p = o + t * d;
      }
      s.xyz.push_back(p);
      s.rgb.push_back({static_cast<std::uint8_t>(40 * (best_label % 6)),
                       static_cast<std::uint8_t>(17 * (best_label / 6)), 128});
      s.view.push_back(best_label == kNone ? kNone : 0);
      s.pixel_u.push_back(u);
      s.pixel_v.push_back(v);
      s.label.push_back(best_label);
    }
  return s;
}

/// Fuses frames from several cameras into one unorganized Scene (invalid pixels dropped, views
/// kept, labels kept).
inline Scene fuse(const std::vector<Scene>& frames) {
  Scene out;
  for (const Scene& f : frames) {
    const auto base = static_cast<std::int32_t>(out.views.size());
    out.views.push_back(f.views.front());
    for (std::size_t p = 0; p < f.size(); ++p) {
      if (!f.xyz[p].allFinite()) continue;
      out.xyz.push_back(f.xyz[p]);
      out.rgb.push_back(f.rgb[p]);
      out.view.push_back(base);
      out.pixel_u.push_back(f.pixel_u[p]);
      out.pixel_v.push_back(f.pixel_v[p]);
      out.label.push_back(f.label[p]);
    }
  }
  return out;
}

/// The standard test room seen from `n` cameras around it, w x h each, fused.
inline Scene fused_room(int n, int w, int h, double noise = 0.0) {
  std::vector<Scene> frames;
  for (int k = 0; k < n; ++k) {
    const double a = -0.6 + 1.2 * k / std::max(1, n - 1);
    const Eigen::Vector3d eye(1.8 * std::sin(a), 1.6, 1.8 * std::cos(a) + 0.2);
    frames.push_back(render_frame(room_boxes(), look_at(eye, {-0.3, 0.6, -1.5}), w, h, noise,
                                  static_cast<std::uint64_t>(k + 1)));
  }
  return fuse(frames);
}

/// A 1.2 m x 1.2 m floor (z = 0, points every 5 mm) seen from 1.3 m above, of colour `near`
/// where y < 0.36 and `far` where y >= 0.36 + blend, blended linearly in between (by default 9 cm:
/// a colour edge blurred over six 1.5 cm voxels, so that the step between a voxel and the voxel it
/// is reached from, and the two before that, passes the growth's distance test of 20; 0: a sharp
/// edge). The whole floor's colour is also scaled by 1 + (shade - 1) x / 1.2 (smooth shading of
/// one surface).
inline Scene two_tone_floor(const Eigen::Vector3f& near, const Eigen::Vector3f& far,
                            float shade = 1.0f, float blend = 0.09f) {
  Scene s;
  s.sensor_origin = Eigen::Vector3d(0.6, 0.6, 1.3);
  for (int i = 0; i < 240; ++i)
    for (int j = 0; j < 240; ++j) {
      const float x = 0.0025f + 0.005f * i, y = 0.0025f + 0.005f * j;
      s.xyz.emplace_back(x, y, 0.0f);
      const float t =
          blend > 0.0f ? std::clamp((y - 0.36f) / blend, 0.0f, 1.0f) : (y < 0.36f ? 0.0f : 1.0f);
      const Eigen::Vector3f c = (near * (1.0f - t) + far * t) * (1.0f + (shade - 1.0f) * x / 1.2f);
      s.rgb.push_back(Rgb{static_cast<std::uint8_t>(std::lround(c.x())),
                          static_cast<std::uint8_t>(std::lround(c.y())),
                          static_cast<std::uint8_t>(std::lround(c.z()))});
    }
  return s;
}

/// Deterministic noise in [-a, a] (splitmix64 of the index).
inline float index_noise(std::uint64_t i, float a) {
  std::uint64_t z = i + 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return a * (2.0f * static_cast<float>(z >> 11) / static_cast<float>(1ull << 53) - 1.0f);
}

/// A 1.2 m x 0.6 m grey height field seen from `above` metres over its centre (0.6, 0.3): a point
/// every 5 mm at (x, y, z(x, y)) plus noise of +-noise_mm along z, none where z is not finite
/// (the noise of grid point k is index_noise(k): skipping points does not change the others').
template <class Height>
Scene height_field(Height z, float noise_mm = 1.0f, double above = 2.0) {
  Scene s;
  s.sensor_origin = Eigen::Vector3d(0.6, 0.3, above);
  std::uint64_t k = 0;
  for (int i = 0; i < 240; ++i)
    for (int j = 0; j < 120; ++j, ++k) {
      const float x = 0.0025f + 0.005f * static_cast<float>(i);
      const float y = 0.0025f + 0.005f * static_cast<float>(j);
      const float h = z(x, y);
      if (!std::isfinite(h)) continue;
      s.xyz.emplace_back(x, y, h + index_noise(k, 0.001f * noise_mm));
      s.rgb.push_back(Rgb{128, 128, 128});
    }
  return s;
}

/// The height field of a surface flat (z = 0) for x below `crease_x` and rising at `deg` degrees
/// beyond it: two faces meeting at a shallow crease (SegmentationParams::voxel_split_crease_deg,
/// session 16).
inline Scene creased_surface(float deg, float crease_x = 0.6f) {
  const float slope = std::tan(deg * static_cast<float>(M_PI) / 180.0f);
  return height_field([=](float x, float) { return std::max(0.0f, x - crease_x) * slope; });
}

/// A sofa-like front under a seat (SegmentationParams::voxel_slab_band, session 13). The seat (z =
/// 0.45, y from the front to 0.6, x in [top_x0, top_x1]) and a front 40 cm tall unless given (x in
/// [0, 1.2], z in [0.05, 0.45]) whose top `band` metres stand `proud` in front of the rest (y =
/// -proud) under the seat only, like seat cushions over a frame; beside the seat the front goes on
/// flush up to 0.45 (the arms' fronts). Points every 5 mm, +-1 mm of noise, seen from (0.6,
/// -1.6, 1.3).
inline Scene sofa_front(float proud, float band, float top_x0 = 0.3f, float top_x1 = 0.9f,
                        int front_rows = 80) {
  Scene s;
  s.sensor_origin = Eigen::Vector3d(0.6, -1.6, 1.3);
  std::uint64_t k = 0;
  const float y0 = std::min(0.0f, -proud);
  for (int i = 0; i < 240; ++i) {
    const float x = 0.0025f + 0.005f * static_cast<float>(i);
    const bool under = x > top_x0 && x < top_x1;
    if (under)
      for (float y = y0 + 0.0025f; y < 0.6f; y += 0.005f, ++k)
        s.xyz.emplace_back(x, y, 0.45f + index_noise(k, 0.001f));
    for (int j = 0; j < front_rows; ++j, ++k) {
      const float z = 0.4475f - 0.005f * static_cast<float>(j);
      const float y = under && z > 0.45f - band ? -proud : 0.0f;
      s.xyz.emplace_back(x, y + index_noise(k, 0.001f), z);
    }
  }
  s.rgb.assign(s.size(), Rgb{90, 80, 70});
  return s;
}

/// A table-like front with no top in the cloud (SegmentationParams::voxel_front_band, session
/// 24): a face 40 cm tall (x in [0, 1.2], z in [0.05, 0.45]) whose top `band` metres stand
/// `proud` in front of the rest (y = -proud), like a table top's front edge over its drawers
/// seen from a camera hardly above the top. Points every 5 mm, +-1 mm of noise, seen from (0.6,
/// -1.6, 0.5).
inline Scene table_front(float proud, float band) {
  Scene s;
  s.sensor_origin = Eigen::Vector3d(0.6, -1.6, 0.5);
  std::uint64_t k = 0;
  for (int i = 0; i < 240; ++i) {
    const float x = 0.0025f + 0.005f * static_cast<float>(i);
    for (int j = 0; j < 80; ++j, ++k) {
      const float z = 0.4475f - 0.005f * static_cast<float>(j);
      const float y = z > 0.45f - band ? -proud : 0.0f;
      s.xyz.emplace_back(x, y + index_noise(k, 0.001f), z);
    }
  }
  s.rgb.assign(s.size(), Rgb{90, 80, 70});
  return s;
}

/// A drawer front between two leg panels' front edges, with no top in the cloud
/// (SegmentationParams::voxel_leg_strip_drop and voxel_leg_strip_recess, session 25), as sim/'s
/// tables: the front x in [0.04, 1.16], z in [0.3, 0.7] at y = 0; the legs' edges x in [0, 0.03]
/// and [1.17, 1.2], z in [leg_bottom, 0.7], `back` behind (y = back); between them the table's
/// body, 2 cm behind, over the front's height (with `back` 0: flush with the front, one plain
/// face). Points every 5 mm, +-1 mm of noise, seen from (0.6, -1.6, 0.9). With `leg_width` the
/// legs' edges are that wide instead of 3 cm (x in [0, leg_width] and [1.2 - leg_width, 1.2]; the
/// body and the front start 1 cm further in).
inline Scene legged_front(float leg_bottom, float back = 0.005f, float leg_width = 0.03f) {
  Scene s;
  s.sensor_origin = Eigen::Vector3d(0.6, -1.6, 0.9);
  std::uint64_t k = 0;
  for (int i = 0; i < 240; ++i) {
    const float x = 0.0025f + 0.005f * static_cast<float>(i);
    const bool leg = x < leg_width || x > 1.2f - leg_width;
    const bool body = !leg && (x < leg_width + 0.01f || x > 1.19f - leg_width);
    const float y = leg ? back : body && back > 0.0f ? 0.02f : 0.0f;
    const float z0 = leg ? leg_bottom : 0.3f;
    for (float z = 0.6975f; z > z0; z -= 0.005f, ++k)
      s.xyz.emplace_back(x, y + index_noise(k, 0.001f), z);
  }
  s.rgb.assign(s.size(), Rgb{90, 80, 70});
  return s;
}

/// A 0.6 m x 0.6 m floor (z = 0, a point every 2.5 mm) seen from 1.3 m above its centre, grey
/// 128, where the points for which amp(x, y) > 0 are written: their rows (along x, 2.5 mm apart)
/// alternate between 128 - amp and 128 + amp. Every 1.5 cm voxel holds three rows of each, so its
/// mean colour is the floor's and its points' brightness deviates from it by amp.
inline Scene written_floor(const std::function<float(float, float)>& amp) {
  Scene s;
  s.sensor_origin = Eigen::Vector3d(0.3, 0.3, 1.3);
  for (int i = 0; i < 240; ++i)
    for (int j = 0; j < 240; ++j) {
      const float x = 0.00125f + 0.0025f * static_cast<float>(i);
      const float y = 0.00125f + 0.0025f * static_cast<float>(j);
      s.xyz.emplace_back(x, y, 0.0f);
      const float a = std::max(0.0f, amp(x, y));
      const auto g = static_cast<std::uint8_t>(std::lround(128.0f + (j % 2 == 0 ? -a : a)));
      s.rgb.push_back(Rgb{g, g, g});
    }
  return s;
}

/// For written_floor: amp inside the square [lo, hi)^2, 0 outside.
inline std::function<float(float, float)> written_square(float amp, float lo, float hi) {
  return [=](float x, float y) { return x >= lo && x < hi && y >= lo && y < hi ? amp : 0.0f; };
}

}  // namespace scenelab::testing
