// What the unit tests share to build scenes without a config: the shipped Panda's kinematics, the
// shipped object library, and box bodies.
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/kinematics/robot_kinematics.h"
#include "core/robot/robot_loader.h"
#include "core/scene/object_library.h"

namespace densereward::testing {

// configs/robots/panda.urdf with its TCP, finger joint and the maker's ready pose.
inline const RobotKinematics& shipped_panda() {
  static const RobotKinematics k = [] {
    RobotOptions o;
    o.urdf = std::string(DR_SOURCE_DIR) + "/configs/robots/panda.urdf";
    o.ee_link = "panda_tcp";
    o.finger_joints = {"panda_finger_joint1"};
    o.home = {0, -M_PI / 4, 0, -3 * M_PI / 4, 0, M_PI / 2, M_PI / 4};
    return RobotKinematics(load_robot(o));
  }();
  return k;
}

// configs/objects/library.yaml.
inline const ObjectLibrary& shipped_library() {
  static const ObjectLibrary lib = ObjectLibrary::load(std::string(DR_SOURCE_DIR) + "/configs/objects/library.yaml");
  return lib;
}

// A static box body centred at `centre`.
inline BodySpec box_body(const std::string& name, const Vec3& centre, const Vec3& size) {
  BodySpec b;
  b.name = name;
  b.pose = Pose(Eigen::Translation3d(centre));
  Geometry g;
  g.type = Geometry::Type::kBox;
  g.size = size;
  b.geoms.push_back(g);
  return b;
}

// A TCP pose pointing straight down at `p`, and the shipped Panda's IK of it from home.
inline Pose top_down(const Vec3& p) {
  Pose t = Pose::Identity();
  t.translation() = p;
  t.linear() = Eigen::AngleAxisd(M_PI, Vec3::UnitX()).toRotationMatrix();
  return t;
}
inline VecX ik_top_down(const Vec3& p) {
  const auto r = shipped_panda().solve_ik(top_down(p), shipped_panda().spec().home);
  if (!r.ok) throw std::runtime_error("no IK for the test pose: " + r.reason);
  return r.q;
}

// A table and a wall standing on it across the robot's reach.
inline std::vector<BodySpec> table_and_wall() {
  return {box_body("table", Vec3(0.45, 0, -0.02), Vec3(1.0, 1.2, 0.04)),
          box_body("wall", Vec3(0.45, 0.0, 0.25), Vec3(0.1, 0.04, 0.5))};
}

}  // namespace densereward::testing
