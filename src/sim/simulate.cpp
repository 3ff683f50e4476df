// View planning, parallel rendering and fusion of simulated Kinect views into one Scene.
#include "scenelab/sim/simulate.hpp"

#include <cmath>
#include <numbers>
#include <thread>

#include "scenelab/core/error.hpp"
#include "scenelab/sim/random.hpp"
#include "scenelab/sim/renderer.hpp"

namespace scenelab::sim {

void SimParams::validate() const {
  auto fail = [](const std::string& what) { throw InvalidArgument(what, "SimParams"); };
  if (kind != "office" && kind != "home") fail("kind '" + kind + "' is not office or home");
  if (views < 1 || views > 36) fail("views " + std::to_string(views) + " is not in 1..36");
  if (!(camera_height_min > 0.1) || !(camera_height_max >= camera_height_min) ||
      !(camera_height_max < 2.2))
    fail("camera height range must satisfy 0.1 < min <= max < 2.2");
  if (!(tilt_min_deg >= -30.0) || !(tilt_max_deg >= tilt_min_deg) || !(tilt_max_deg <= 60.0))
    fail("tilt range must satisfy -30 <= min <= max <= 60 degrees");
  if (!(registration_tilt_deg >= 0.0 && registration_tilt_deg < 10.0) ||
      !(registration_yaw_deg >= 0.0 && registration_yaw_deg < 10.0) ||
      !(registration_translation >= 0.0 && registration_translation < 0.5))
    fail("registration errors must be in [0, 10) degrees and [0, 0.5) m");
  if (threads < 1 || threads > 64) fail("threads must be in 1..64");
  kinect.validate();
}

Eigen::Isometry3d camera_pose(const Eigen::Vector3d& position, double yaw, double tilt) {
  const Eigen::Vector3d forward(std::cos(yaw) * std::cos(tilt), std::sin(yaw) * std::cos(tilt),
                                -std::sin(tilt));
  const Eigen::Vector3d right(std::sin(yaw), -std::cos(yaw), 0.0);
  const Eigen::Vector3d down = forward.cross(right);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear().col(0) = right;
  pose.linear().col(1) = down;
  pose.linear().col(2) = forward;
  pose.translation() = position;
  return pose;
}

std::vector<ViewPlan> plan_views(const RoomModel& room, const SimParams& params) {
  params.validate();
  const double deg = std::numbers::pi / 180.0;
  Rng rng(hash_combine(params.seed, 0x7e1e5ULL));
  const double height = rng.uniform(params.camera_height_min, params.camera_height_max);
  const Eigen::Vector2d focus_dir = room.focus_xy - room.robot_xy;
  const double focus_yaw = std::atan2(focus_dir.y(), focus_dir.x());
  const int n = params.single_view ? 1 : params.views;
  const double start = params.single_view ? focus_yaw : rng.uniform(0.0, 2 * std::numbers::pi);
  std::vector<ViewPlan> plans;
  for (int i = 0; i < n; ++i) {
    const double yaw = start + 2 * std::numbers::pi * i / n + rng.uniform(-3.0, 3.0) * deg;
    const double tilt = rng.uniform(params.tilt_min_deg, params.tilt_max_deg) * deg;
    const Eigen::Vector3d pos(room.robot_xy.x() + rng.uniform(-0.05, 0.05),
                              room.robot_xy.y() + rng.uniform(-0.05, 0.05),
                              height + rng.uniform(-0.01, 0.01));
    ViewPlan plan;
    plan.true_pose = camera_pose(pos, yaw, tilt);
    // Error: rotate about the floor point under the robot, then translate.
    const double ex = rng.normal(0.0, params.registration_tilt_deg * deg);
    const double ey = rng.normal(0.0, params.registration_tilt_deg * deg);
    const double ez = rng.normal(0.0, params.registration_yaw_deg * deg);
    const Eigen::Matrix3d r = (Eigen::AngleAxisd(ez, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(ey, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(ex, Eigen::Vector3d::UnitX()))
                                  .toRotationMatrix();
    const Eigen::Vector3d pivot(room.robot_xy.x(), room.robot_xy.y(), 0.0);
    const Eigen::Vector3d shift =
        Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal()) * params.registration_translation;
    Eigen::Isometry3d error = Eigen::Isometry3d::Identity();
    error.linear() = r;
    error.translation() = pivot - r * pivot + shift;
    plan.estimated_pose = error * plan.true_pose;
    plans.push_back(plan);
  }
  return plans;
}

Scene capture_scene(const RoomModel& room, const SimParams& params) {
  params.validate();
  const std::vector<ViewPlan> plans = plan_views(room, params);
  const Renderer renderer(room);
  KinectModel kinect = params.kinect;
  if (kinect.distortion_seed == 0) kinect.distortion_seed = hash_combine(params.seed, 0xd15ULL);
  const int n = static_cast<int>(plans.size());
  std::vector<RenderedView> rendered(static_cast<std::size_t>(n));
  auto work = [&](int first, int step) {
    for (int i = first; i < n; i += step)
      rendered[static_cast<std::size_t>(i)] =
          renderer.render(plans[static_cast<std::size_t>(i)].true_pose, kinect,
                          hash4(params.seed, 0x5e750ULL, static_cast<std::uint64_t>(i), 0));
  };
  const int threads = std::min(params.threads, n);
  if (threads <= 1) {
    work(0, 1);
  } else {
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(work, t, threads);
    work(0, threads);
    for (auto& th : pool) th.join();
  }
  const Intrinsics k = params.kinect.intrinsics();
  Scene scene;
  scene.kind = room.kind;
  std::size_t expected = 0;
  for (const auto& r : rendered)
    for (float z : r.depth) expected += z > 0.0f ? 1 : 0;
  if (!params.single_view && params.checkerboard) expected = expected / 2 + 16;
  for (auto* v :
       {&scene.view, &scene.pixel_u, &scene.pixel_v, &scene.label, &scene.instance, &scene.segment})
    v->reserve(expected);
  scene.xyz.reserve(expected);
  scene.rgb.reserve(expected);
  const auto& faces = renderer.faces();
  for (int i = 0; i < n; ++i) {
    const RenderedView& r = rendered[static_cast<std::size_t>(i)];
    const Eigen::Isometry3f pose = plans[static_cast<std::size_t>(i)].estimated_pose.cast<float>();
    for (int v = 0; v < r.height; ++v) {
      const cv::Vec3b* row = r.rgb.ptr<cv::Vec3b>(v);
      for (int u = 0; u < r.width; ++u) {
        if (!params.single_view && params.checkerboard && ((u + v + i) & 1) != 0) continue;
        const std::size_t idx = static_cast<std::size_t>(v) * r.width + u;
        const float z = r.depth[idx];
        if (!(z > 0.0f)) continue;
        const Eigen::Vector3f pc(static_cast<float>((u - k.cx) / k.fx) * z,
                                 static_cast<float>((v - k.cy) / k.fy) * z, z);
        const FaceGeometry& g = faces[static_cast<std::size_t>(r.face[idx])];
        scene.xyz.push_back(pose * pc);
        scene.rgb.push_back(Rgb{row[u][2], row[u][1], row[u][0]});
        scene.view.push_back(i);
        scene.pixel_u.push_back(u);
        scene.pixel_v.push_back(v);
        scene.label.push_back(g.label);
        scene.instance.push_back(g.instance);
        scene.segment.push_back(g.piece);
      }
    }
    View view;
    view.pose = plans[static_cast<std::size_t>(i)].estimated_pose;
    view.intrinsics = k;
    view.rgb = r.rgb;
    scene.views.push_back(std::move(view));
  }
  if (params.single_view) scene.sensor_origin = plans.front().estimated_pose.translation();
  return scene;
}

Scene simulate_scene(const SimParams& params) {
  params.validate();
  const RoomModel room = generate_room(params.kind, params.seed, params.room);
  return capture_scene(room, params);
}

}  // namespace scenelab::sim
