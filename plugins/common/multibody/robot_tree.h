// RobotTree: the robot of a WorldSpec as the moving bodies a maximal-coordinate-free engine builds.
//
// Bullet's btMultiBody and Simbody's mobilized bodies both want one body per moving joint. URDF
// robots also carry fixed joints (flanges, hands, tool frames); this helper merges every link
// that hangs from its parent by a fixed joint into that parent ("rigid groups"), sums their mass
// properties exactly (parallel-axis theorem), and keeps each URDF link's offset in its group so a
// backend can report every link's pose. It also classifies joints (arm, finger, mimic) and refuses
// joint types a backend cannot build, naming the joint and the backend.
//
// Plugin-side code: depends on the SDK only.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "densereward/status.h"
#include "densereward/world.h"

namespace densereward::multibody {

struct Group {
  std::string root_link;       // the link whose frame is the group's frame
  int parent = -1;             // index of the parent group; -1: the fixed base
  int joint = -1;              // index into RobotSpec::joints of the moving joint above it
  Inertial inertial;           // merged, in the group frame
  std::vector<Geometry> collisions;  // every member link's collisions, in the group frame
};

struct Principal {
  Vec3 moments = Vec3::Zero();                     // principal moments of inertia
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  // columns: principal axes in the body frame
};

// Principal moments and axes of an inertia about its COM (right-handed axes). Both multibody
// engines want a diagonal inertia, so a body's frame is placed at its COM along these axes.
Principal principal_axes(const Eigen::Matrix3d& inertia);

enum class JointRole { kArm, kFinger, kMimicFinger, kPassive };

struct RobotTree {
  std::vector<Group> groups;            // groups[0] is the base group (parent -1, joint -1)
  std::vector<int> link_group;          // per RobotSpec::links entry: its group
  std::vector<Pose> link_in_group;      // per RobotSpec::links entry: link frame in its group frame
  std::vector<JointRole> joint_role;    // per RobotSpec::joints entry
  std::vector<int> arm_joints;          // RobotSpec::joints indices in RobotSpec::arm_joints order
  std::vector<int> finger_joints;       // finger joints (primaries and mimics), in joint order
  double finger_travel = 0.04;          // upper limit of a finger joint
  std::map<std::string, int> link_index;  // RobotSpec::links index by link name
};

// WorldSpec::bodies index by body name; refuses a body named like another body or a robot link.
Result<std::map<std::string, int>> index_bodies(const WorldSpec& world, const std::string& backend);

// Builds the tree. `backend` names the engine in messages. Refuses floating and planar joints
// (neither engine's robot builder represents them), a mimic of a joint that is not a finger, and
// links or joints missing from the tree.
Result<RobotTree> make_robot_tree(const RobotSpec& robot, const std::string& backend);

// Merges b (given in frame F by the pose of its frame in F) into a, both about their COMs.
Inertial combine(const Inertial& a, const Inertial& b, const Pose& b_in_a);

}  // namespace densereward::multibody
