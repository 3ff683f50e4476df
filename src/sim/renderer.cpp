// Z-buffer rasterizer, Kinect sensor model and procedural shading for the simulator. Faces are
// near-plane clipped convex quads drawn as triangle fans with 1/z interpolation; the depth of a
// covered pixel is then recomputed exactly by intersecting its ray with the face's plane.
#include "scenelab/sim/renderer.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "scenelab/sim/random.hpp"

namespace scenelab::sim {
namespace {

constexpr double kNear = 0.05;

struct ScreenVertex {
  double x, y, inv_z;
};

// Smooth value noise in [0, 1] on the integer lattice of (x, y).
float value_noise(double x, double y, std::uint64_t seed) {
  const double fx = std::floor(x), fy = std::floor(y);
  const auto xi = static_cast<std::int64_t>(fx), yi = static_cast<std::int64_t>(fy);
  double tx = x - fx, ty = y - fy;
  tx = tx * tx * (3 - 2 * tx);
  ty = ty * ty * (3 - 2 * ty);
  auto h = [&](std::int64_t i, std::int64_t j) {
    return to_unit(hash4(seed, static_cast<std::uint64_t>(i), static_cast<std::uint64_t>(j), 7));
  };
  const double a = h(xi, yi), b = h(xi + 1, yi), c = h(xi, yi + 1), d = h(xi + 1, yi + 1);
  return static_cast<float>((a * (1 - tx) + b * tx) * (1 - ty) + (c * (1 - tx) + d * tx) * ty);
}

double fract(double x) { return x - std::floor(x); }

// Albedo of a face point at face coordinates (a, b) in metres.
Eigen::Vector3f albedo(const FaceGeometry& f, double a, double b) {
  const std::uint64_t s = f.texture_seed;
  const Eigen::Vector3f& c = f.colour;
  switch (f.material) {
    case Material::kPaint:
      return c * (0.95f + 0.05f * value_noise(a * 4, b * 4, s));
    case Material::kWood: {
      const double grain =
          std::sin(2 * 3.14159265 * (a * 14 + 2.5 * value_noise(a * 1.5, b * 7, s)));
      return c * static_cast<float>(0.84 + 0.1 * grain + 0.06 * value_noise(a * 40, b * 3, s + 1));
    }
    case Material::kCarpet:
      return c * (0.78f + 0.22f * value_noise(a * 90, b * 90, s));
    case Material::kFabric: {
      const float weave =
          0.9f + 0.1f * static_cast<float>(std::abs(std::sin(a * 400) * std::sin(b * 400)));
      return c * weave * (0.85f + 0.15f * value_noise(a * 30, b * 30, s));
    }
    case Material::kPlastic:
      return c * (0.96f + 0.04f * value_noise(a * 12, b * 12, s));
    case Material::kMetal:
      return c * (0.88f + 0.12f * value_noise(a * 3, b * 60, s));
    case Material::kScreen: {
      const bool window = value_noise(a * 7, b * 7, s) > 0.62f;
      return window ? Eigen::Vector3f(0.75f, 0.78f, 0.80f) : Eigen::Vector3f(0.06f, 0.10f, 0.22f);
    }
    case Material::kKeyboard: {
      const bool gap = fract(a / 0.019) < 0.15 || fract(b / 0.019) < 0.15;
      return c * (gap ? 0.45f : 1.0f) + Eigen::Vector3f::Constant(gap ? 0.0f : 0.08f);
    }
    case Material::kPaper: {
      const double row = b / 0.009;
      const bool ink = fract(row) < 0.35 && value_noise(a * 70, std::floor(row), s) > 0.45f;
      return c * (ink ? 0.35f : 1.0f);
    }
    case Material::kBook: {
      const bool band = fract(b * 4 + 0.3 * value_noise(a, b, s)) < 0.12;
      return c * (band ? 0.55f : (0.9f + 0.1f * value_noise(a * 20, b * 20, s)));
    }
    case Material::kGlass:
      return c * (1.0f + 0.15f * value_noise(a * 0.8, b * 0.8, s));
    case Material::kTile: {
      const bool grout = fract(a / 0.3) < 0.02 || fract(b / 0.3) < 0.02;
      return c * (grout ? 0.6f : (0.92f + 0.08f * value_noise(a * 8, b * 8, s)));
    }
  }
  return c;
}

// Sutherland-Hodgman against z >= kNear.
int clip_near(const std::array<Eigen::Vector3d, 4>& in, std::array<Eigen::Vector3d, 8>& out) {
  int n = 0;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d& a = in[i];
    const Eigen::Vector3d& b = in[(i + 1) % 4];
    const bool ia = a.z() >= kNear, ib = b.z() >= kNear;
    if (ia) out[n++] = a;
    if (ia != ib) {
      const double t = (kNear - a.z()) / (b.z() - a.z());
      out[n++] = a + t * (b - a);
    }
  }
  return n;
}

}  // namespace

Renderer::Renderer(const RoomModel& room) : room_(room) {
  faces_.reserve(room.boxes.size() * 6);
  for (std::size_t i = 0; i < room.boxes.size(); ++i) {
    const Box& bx = room.boxes[i];
    const Eigen::Matrix3d r = bx.pose.linear();
    for (int f = 0; f < 6; ++f) {
      const int axis = f / 2;
      const double sign = f % 2 == 0 ? 1.0 : -1.0;
      const int ua = (axis + 1) % 3, va = (axis + 2) % 3;
      FaceGeometry g;
      g.normal = sign * r.col(axis);
      g.centre = bx.pose * (sign * bx.half[axis] * Eigen::Vector3d::Unit(axis));
      g.tangent_u = r.col(ua);
      g.tangent_v = r.col(va);
      g.half_u = bx.half[ua];
      g.half_v = bx.half[va];
      g.box = static_cast<std::int32_t>(i);
      g.label = bx.label[f];
      g.piece = bx.piece[f];
      g.instance = bx.instance;
      g.material = bx.material[f];
      g.colour = bx.colour;
      g.texture_seed = bx.texture_seed * 6u + static_cast<std::uint32_t>(f);
      faces_.push_back(g);
    }
  }
}

void Renderer::rasterize(const Eigen::Isometry3d& camera_to_world, const Intrinsics& k,
                         std::vector<float>& depth, std::vector<std::int32_t>& face) const {
  const int w = k.width, h = k.height;
  std::vector<float> inv_z(static_cast<std::size_t>(w) * h, 0.0f);
  face.assign(static_cast<std::size_t>(w) * h, kNone);
  const Eigen::Isometry3d world_to_camera = camera_to_world.inverse();
  const Eigen::Matrix3d rot = world_to_camera.linear();
  std::array<Eigen::Vector3d, 4> quad;
  std::array<Eigen::Vector3d, 8> clipped;
  std::array<ScreenVertex, 8> sv;
  for (std::size_t fi = 0; fi < faces_.size(); ++fi) {
    const FaceGeometry& g = faces_[fi];
    const Eigen::Vector3d c = world_to_camera * g.centre;
    const Eigen::Vector3d n = rot * g.normal;
    if (n.dot(c) >= 0.0) continue;  // back face (the camera is at the origin)
    const Eigen::Vector3d du = rot * (g.half_u * g.tangent_u), dv = rot * (g.half_v * g.tangent_v);
    quad = {c - du - dv, c + du - dv, c + du + dv, c - du + dv};
    const int m = clip_near(quad, clipped);
    if (m < 3) continue;
    double xmin = 1e30, xmax = -1e30, ymin = 1e30, ymax = -1e30;
    for (int i = 0; i < m; ++i) {
      const double iz = 1.0 / clipped[i].z();
      sv[i] = {k.fx * clipped[i].x() * iz + k.cx, k.fy * clipped[i].y() * iz + k.cy, iz};
      xmin = std::min(xmin, sv[i].x);
      xmax = std::max(xmax, sv[i].x);
      ymin = std::min(ymin, sv[i].y);
      ymax = std::max(ymax, sv[i].y);
    }
    if (xmax < 0 || ymax < 0 || xmin > w - 1 || ymin > h - 1) continue;
    for (int t = 1; t + 1 < m; ++t) {
      const ScreenVertex& a = sv[0];
      const ScreenVertex& b = sv[t];
      const ScreenVertex& cc = sv[t + 1];
      const double area = (b.x - a.x) * (cc.y - a.y) - (b.y - a.y) * (cc.x - a.x);
      if (std::abs(area) < 1e-12) continue;
      const double s = area > 0 ? 1.0 : -1.0;
      const int u0 = std::max(0, static_cast<int>(std::ceil(std::min({a.x, b.x, cc.x}))));
      const int u1 = std::min(w - 1, static_cast<int>(std::floor(std::max({a.x, b.x, cc.x}))));
      const int v0 = std::max(0, static_cast<int>(std::ceil(std::min({a.y, b.y, cc.y}))));
      const int v1 = std::min(h - 1, static_cast<int>(std::floor(std::max({a.y, b.y, cc.y}))));
      if (u0 > u1 || v0 > v1) continue;
      // Edge functions e_i(x, y) = A_i x + B_i y + C_i, scaled by s so that inside is >= 0.
      auto edge = [&](const ScreenVertex& p, const ScreenVertex& q, double& ea, double& eb,
                      double& ec) {
        ea = s * (p.y - q.y);
        eb = s * (q.x - p.x);
        ec = s * (p.x * q.y - p.y * q.x);
      };
      double a0, b0, c0, a1, b1, c1, a2, b2, c2;
      edge(b, cc, a0, b0, c0);  // weight of a
      edge(cc, a, a1, b1, c1);  // weight of b
      edge(a, b, a2, b2, c2);   // weight of c
      const double inv_area = 1.0 / (s * area);
      const auto face_id = static_cast<std::int32_t>(fi);
      for (int v = v0; v <= v1; ++v) {
        double w0 = a0 * u0 + b0 * v + c0, w1 = a1 * u0 + b1 * v + c1, w2 = a2 * u0 + b2 * v + c2;
        float* row_z = inv_z.data() + static_cast<std::size_t>(v) * w;
        std::int32_t* row_f = face.data() + static_cast<std::size_t>(v) * w;
        for (int u = u0; u <= u1; ++u, w0 += a0, w1 += a1, w2 += a2) {
          if (w0 < 0 || w1 < 0 || w2 < 0) continue;
          const auto iz =
              static_cast<float>((w0 * a.inv_z + w1 * b.inv_z + w2 * cc.inv_z) * inv_area);
          if (iz > row_z[u]) {
            row_z[u] = iz;
            row_f[u] = face_id;
          }
        }
      }
    }
  }
  // Exact depth: intersect each covered pixel's ray with its face plane.
  depth.assign(static_cast<std::size_t>(w) * h, 0.0f);
  std::vector<Eigen::Vector4d> planes(faces_.size());
  for (std::size_t fi = 0; fi < faces_.size(); ++fi) {
    const Eigen::Vector3d n = rot * faces_[fi].normal;
    planes[fi] << n, n.dot(world_to_camera * faces_[fi].centre);
  }
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * w + u;
      if (face[i] == kNone) continue;
      const Eigen::Vector4d& p = planes[face[i]];
      const double dx = (u - k.cx) / k.fx, dy = (v - k.cy) / k.fy;
      const double denom = p[0] * dx + p[1] * dy + p[2];
      const double z = denom < -1e-9 ? p[3] / denom : 1.0 / inv_z[i];
      depth[i] = static_cast<float>(z > 0 ? z : 1.0 / inv_z[i]);
    }
}

RenderedView Renderer::render(const Eigen::Isometry3d& camera_to_world, const KinectModel& kinect,
                              std::uint64_t noise_seed) const {
  const Intrinsics k = kinect.intrinsics();
  RenderedView out;
  out.width = k.width;
  out.height = k.height;
  std::vector<float> ideal;
  rasterize(camera_to_world, k, ideal, out.face);
  const int w = k.width, h = k.height;
  out.depth.assign(ideal.size(), 0.0f);
  out.rgb = cv::Mat(h, w, CV_8UC3, cv::Scalar(0, 0, 0));
  const Eigen::Matrix3d r_wc = camera_to_world.linear();
  const Eigen::Vector3d cam = camera_to_world.translation();
  const Eigen::Vector3d light = room_.light;
  for (int v = 0; v < h; ++v) {
    cv::Vec3b* row = out.rgb.ptr<cv::Vec3b>(v);
    for (int u = 0; u < w; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * w + u;
      const std::int32_t fi = out.face[i];
      if (fi == kNone) continue;
      const FaceGeometry& g = faces_[fi];
      const double z = ideal[i];
      const Eigen::Vector3d ray((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
      const Eigen::Vector3d dir_w = r_wc * ray.normalized();
      const Eigen::Vector3d p = cam + r_wc * (ray * z);
      const auto pix = static_cast<std::uint64_t>(i);
      // --- depth ---
      const double cos_inc = std::abs(dir_w.dot(g.normal));
      double keep = 1.0 - kinect.grazing_dropout(cos_inc);
      keep *= 1.0 - kinect.random_dropout;
      if (g.material == Material::kGlass) keep *= 0.15;
      bool edge = false;
      const int nu[4] = {u - 1, u + 1, u, u};
      const int nv[4] = {v, v, v - 1, v + 1};
      for (int j = 0; j < 4 && !edge; ++j) {
        if (nu[j] < 0 || nv[j] < 0 || nu[j] >= w || nv[j] >= h) continue;
        const std::size_t ni = static_cast<std::size_t>(nv[j]) * w + nu[j];
        edge = out.face[ni] == kNone || std::abs(ideal[ni] - z) > kinect.edge_jump * z;
      }
      if (edge) keep *= 1.0 - kinect.edge_dropout;
      const bool in_range = z >= kinect.min_range && z <= kinect.max_range;
      if (in_range && to_unit(hash4(noise_seed, pix, 1, 0)) < keep) {
        const double distortion =
            kinect.distortion_amplitude *
            (2.0 * value_noise(u / kinect.distortion_cell, v / kinect.distortion_cell,
                               kinect.distortion_seed) -
             1.0);
        const double measured = kinect.measured_depth(z * (1.0 + distortion),
                                                      hash_normal(hash4(noise_seed, pix, 2, 0)));
        if (measured >= kinect.min_range && measured <= kinect.max_range)
          out.depth[i] = static_cast<float>(measured);
      }
      // --- colour ---
      const Eigen::Vector3d rel = p - g.centre;
      Eigen::Vector3f a = albedo(g, rel.dot(g.tangent_u), rel.dot(g.tangent_v));
      const Eigen::Vector3d to_light = light - p;
      const double dist2 = to_light.squaredNorm();
      const double diffuse = std::max(0.0, g.normal.dot(to_light) / std::sqrt(dist2));
      const double shade = 0.38 + 0.9 * diffuse / (1.0 + 0.08 * dist2);
      const bool emissive = g.material == Material::kScreen || g.material == Material::kGlass;
      const double gain = emissive ? 1.0 : shade;
      for (int ch = 0; ch < 3; ++ch) {
        const double noise = kinect.rgb_noise_sigma *
                             hash_normal(hash4(noise_seed, pix, 3, static_cast<std::uint64_t>(ch)));
        const double value = 255.0 * std::clamp(a[ch] * gain, 0.0, 1.0) + noise;
        row[u][2 - ch] = static_cast<std::uint8_t>(std::clamp(std::lround(value), 0L, 255L));
      }
    }
  }
  return out;
}

cv::Vec3b label_colour(std::int32_t label) {
  static const std::array<cv::Vec3b, 17> palette = {
      cv::Vec3b(180, 119, 31),  cv::Vec3b(14, 127, 255),  cv::Vec3b(44, 160, 44),
      cv::Vec3b(40, 39, 214),   cv::Vec3b(189, 103, 148), cv::Vec3b(75, 86, 140),
      cv::Vec3b(194, 119, 227), cv::Vec3b(34, 189, 188),  cv::Vec3b(207, 190, 23),
      cv::Vec3b(232, 199, 174), cv::Vec3b(120, 187, 255), cv::Vec3b(138, 223, 152),
      cv::Vec3b(150, 152, 255), cv::Vec3b(213, 176, 197), cv::Vec3b(148, 156, 196),
      cv::Vec3b(210, 182, 247), cv::Vec3b(141, 219, 219)};
  if (label < 0 || label >= static_cast<std::int32_t>(palette.size()))
    return cv::Vec3b(110, 110, 110);
  return palette[static_cast<std::size_t>(label)];
}

cv::Mat label_image(const RenderedView& view, const Renderer& renderer) {
  cv::Mat out(view.height, view.width, CV_8UC3, cv::Scalar(0, 0, 0));
  for (int v = 0; v < view.height; ++v)
    for (int u = 0; u < view.width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * view.width + u;
      if (view.face[i] == kNone || view.depth[i] <= 0.0f) continue;
      out.at<cv::Vec3b>(v, u) = label_colour(renderer.faces()[view.face[i]].label);
    }
  return out;
}

}  // namespace scenelab::sim
