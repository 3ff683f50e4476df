// The room model: a procedural office or home as a list of oriented boxes, each face carrying a
// class (LabelSet index or kNone), a ground-truth part piece and a material, plus the object
// instances the boxes belong to. Only layout lives here (what is where); rendering and capture
// are in renderer.hpp and simulate.hpp.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "scenelab/core/label_set.hpp"
#include "scenelab/core/scene.hpp"

namespace scenelab::sim {

/// Surface materials: they choose the procedural texture and some sensor effects (glass).
enum class Material : std::uint8_t {
  kPaint,
  kWood,
  kCarpet,
  kFabric,
  kPlastic,
  kMetal,
  kScreen,
  kKeyboard,
  kPaper,
  kBook,
  kGlass,
  kTile,
};

/// Face order of a Box (in its own frame): +x, -x, +y, -y, +z, -z.
enum BoxFace : int { kPosX = 0, kNegX = 1, kPosY = 2, kNegY = 3, kPosZ = 4, kNegZ = 5 };

/// One oriented box: pose maps box coordinates (the box spans [-half, +half]) to the world.
struct Box {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  Eigen::Vector3d half = Eigen::Vector3d::Constant(0.5);
  std::array<std::int32_t, 6> label{kNone, kNone, kNone, kNone, kNone, kNone};
  std::array<std::int32_t, 6> piece{kNone, kNone, kNone, kNone, kNone, kNone};
  std::array<Material, 6> material{Material::kPaint, Material::kPaint, Material::kPaint,
                                   Material::kPaint, Material::kPaint, Material::kPaint};
  std::int32_t instance = kNone;
  Eigen::Vector3f colour = Eigen::Vector3f::Constant(0.7f);  ///< linear RGB in [0, 1]
  std::uint32_t texture_seed = 0;
};

/// A ground-truth part piece: one physical part (a desk's left leg panel, one drawer front, one
/// wall panel, the top of a computer case). The simulator writes piece ids into Scene::segment;
/// they are the ground-truth segments the realism statistics use.
struct Piece {
  std::int32_t instance = kNone;
  std::int32_t label = kNone;
};

/// An object instance: what it is (e.g. "desk", "chair", "wall", "clutter:bin") and which
/// object of the LabelSet it is (index into LabelSet::objects, or -1 for unlabelled clutter).
/// Every piece of an instance has a label of that object's parts, or kNone.
struct ObjectInstance {
  std::string kind;
  int object = -1;
};

struct RoomModel {
  std::string kind;  ///< "office" or "home"
  LabelSet labels;
  double width = 0.0;   ///< room extent along x, metres (the room spans [0, width] x [0, depth])
  double depth = 0.0;   ///< along y
  double height = 0.0;  ///< ceiling height
  std::vector<Box> boxes;
  std::vector<Piece> pieces;
  std::vector<ObjectInstance> objects;                 ///< index = instance id
  Eigen::Vector2d robot_xy = Eigen::Vector2d::Zero();  ///< a free spot where the robot stands
  Eigen::Vector2d focus_xy = Eigen::Vector2d::Zero();  ///< the main furniture (single-view aim)
  Eigen::Vector3d light = Eigen::Vector3d::Zero();     ///< ceiling light position
};

/// Layout options (defaults give the realistic office/home variation documented in
/// docs/simulator.md).
struct RoomParams {
  double clutter = 1.0;  ///< scales the number of unlabelled clutter objects (0: none)
};

/// A procedural room of `kind` ("office" or "home"), fully determined by `seed`.
/// Throws InvalidArgument for an unknown kind.
RoomModel generate_room(const std::string& kind, std::uint64_t seed, const RoomParams& params = {});

/// Throws InvalidArgument when a box names a piece, instance or label out of range, or a piece's
/// label or instance disagrees with the boxes that use it.
void check_room(const RoomModel& room);

}  // namespace scenelab::sim
