// WorldSpec: the backend-independent description of a robot and a tabletop scene.
//
// The core reads the robot's URDF (urdfdom) and its meshes (assimp), samples the scene from the
// episode seed, and hands a physics backend one WorldSpec. A backend builds its own model from
// this description only, so the same config runs on every engine and the renderer can draw any
// engine's state from the same geometry. Everything is in SI units; link frames follow URDF
// conventions (joint origin in the parent link frame, axis in the joint frame).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "densereward/types.h"

namespace densereward {

struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices;  // in the geometry frame, already scaled
  std::vector<Eigen::Vector3i> faces;     // counter-clockwise seen from outside
  std::string source;                     // file it came from, for messages
};

// How a surface looks to a renderer (physics engines ignore it). The defaults are MuJoCo's default
// material: a renderer draws a Geometry with a default Material exactly as one without.
struct Texture {
  enum class Kind { kNone, kChecker, kGradient, kNoise, kImage };
  Kind kind = Kind::kNone;
  std::string name;  // what was drawn, for records and messages ("checker", "textures/wood.png")
  // kChecker: the two squares; kGradient: from rgb1 to rgb2; kNoise: rgb1 with `noise` of the texels rgb2.
  Eigen::Vector3f rgb1{1.0f, 1.0f, 1.0f}, rgb2{0.0f, 0.0f, 0.0f};
  float noise = 0.0f;
  std::shared_ptr<const Image> image;  // kImage: RGB texels, top row first
  float repeat = 1.0f;                 // tiles per metre, the same in the world whatever the body's size
};

struct Material {
  Texture texture;
  float specular = 0.5f, shininess = 0.5f, reflectance = 0.0f;  // each in [0, 1]
  [[nodiscard]] bool is_default() const {
    return texture.kind == Texture::Kind::kNone && specular == 0.5f && shininess == 0.5f && reflectance == 0.0f;
  }
};

struct Geometry {
  enum class Type { kBox, kSphere, kCylinder, kCapsule, kMesh, kPlane };
  Type type = Type::kBox;
  // kBox: full extents x,y,z. kSphere: radius in x. kCylinder/kCapsule: radius x, full length y
  // (along the local z axis). kPlane: infinite, normal +z.
  Vec3 size = Vec3::Zero();
  std::shared_ptr<const TriangleMesh> mesh;  // kMesh only
  Pose origin = Pose::Identity();            // in the owning link or body frame
  Eigen::Vector4f rgba{0.7f, 0.7f, 0.7f, 1.0f};  // multiplies the texture's colours when there is one
  Material material;
  std::string name;
};

struct Inertial {
  double mass = 0.0;
  Vec3 com = Vec3::Zero();                       // in the link frame
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  // about the COM, in the link frame axes
};

struct LinkSpec {
  std::string name;
  Inertial inertial;
  std::vector<Geometry> visuals;
  std::vector<Geometry> collisions;
};

struct JointSpec {
  enum class Type { kRevolute, kContinuous, kPrismatic, kFixed, kFloating, kPlanar };
  std::string name;
  Type type = Type::kFixed;
  std::string parent, child;      // link names
  Pose origin = Pose::Identity(); // child joint frame in the parent link frame
  Vec3 axis = Vec3::UnitZ();
  double lower = 0.0, upper = 0.0;  // limits (ignored for continuous/fixed)
  double velocity_limit = 0.0;
  double effort_limit = 0.0;
  double damping = 0.0, friction = 0.0;
  std::string mimic_joint;  // empty unless this joint mimics another
  double mimic_multiplier = 1.0, mimic_offset = 0.0;
};

struct RobotSpec {
  std::string name;
  std::string source;  // URDF path, for messages
  std::vector<LinkSpec> links;
  std::vector<JointSpec> joints;  // in tree order: a joint's parent link appears before its child
  std::string base_link;
  std::string ee_link;                   // the tool centre point frame
  std::vector<std::string> arm_joints;   // the controlled arm joints, base to tip
  std::vector<std::string> finger_joints;
  VecX home;                             // arm joint positions
  Pose base_pose = Pose::Identity();     // where the base link sits in the world
};

struct BodySpec {
  enum class Role { kTable, kObject, kContainer, kDistractor, kStatic };
  std::string name;
  Role role = Role::kStatic;
  bool dynamic = false;  // free-floating body (objects) vs welded to the world (table)
  Pose pose = Pose::Identity();
  Inertial inertial;
  std::vector<Geometry> geoms;  // what the engines simulate (and what is drawn when `visuals` is empty)
  double friction = 1.0;
  std::vector<Geometry> visuals;  // what a renderer draws when given (an asset's visual meshes)
};

struct LightSpec {
  Vec3 position{0, 0, 3};
  Vec3 direction{0, 0, -1};
  Eigen::Vector3f diffuse{0.7f, 0.7f, 0.7f};  // colour times intensity
  Eigen::Vector3f specular{0.3f, 0.3f, 0.3f};
  bool directional = false;  // a sun (direction only) rather than a spotlight at `position`
  bool cast_shadow = false;  // drawn only by a renderer with shadows available
};

struct WorldSpec {
  RobotSpec robot;
  std::vector<BodySpec> bodies;
  std::vector<LightSpec> lights;
  Vec3 gravity{0, 0, -9.81};
  double timestep = 0.002;  // physics step, seconds
};

}  // namespace densereward
