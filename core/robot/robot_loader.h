// Builds the SDK's RobotSpec from a URDF (urdfdom) and its meshes (assimp), or from MJCF
// (core/robot/mjcf_robot.h), and checks that it fits what the pipeline needs: an end-effector link
// reachable from the base through the named arm joints, the named finger joints, and a home pose of
// the right length within limits.
#pragma once

#include <string>
#include <vector>

#include "densereward/world.h"

namespace densereward {

struct RobotOptions {
  std::string urdf;                        // path to the URDF file, or
  std::string mjcf;                        // the MJCF file (core/robot/mjcf_robot.h)
  std::string gripper_mjcf;                // with mjcf: the gripper's own MJCF, or empty
  std::string gripper_attach;              // the arm's body or site the gripper is fixed to
  std::string ee_link;                     // tool centre point link
  std::vector<std::string> arm_joints;     // empty: every moving joint from base to ee_link
  std::vector<std::string> finger_joints;  // prismatic joints of the gripper
  std::vector<double> home;                // arm joint positions
  Pose base_pose = Pose::Identity();
};

// The robot: section applied to a read model (`spec.source` names it): the end-effector link, the
// arm joints (on the path to it, revolute, continuous or prismatic; empty: every moving joint on
// it), the finger joints (prismatic), the home pose (within limits). Throws ConfigError.
void apply_robot_options(RobotSpec& spec, const RobotOptions& options);
// The moving joints from the base to `ee_link`, base first; ConfigError when there is no path.
std::vector<std::string> arm_joints_to(const RobotSpec& spec, const std::string& ee_link);

// From the URDF or, when options.mjcf is given, the MJCF. Throws ConfigError naming the file, link
// or joint.
RobotSpec load_robot(const RobotOptions& options);

// A rigid object described by a URDF (pybullet_data's, a model zoo's): one link, or links joined by
// fixed joints, merged into the root link's frame. Collision and visual geometry as the URDF gives
// them (meshes with the URDF's scale); the inertial the links declare, summed about their common
// centre of mass (mass 0 when no link declares one). Throws ConfigError naming the file when it
// does not parse, has a moving joint, or has no collision geometry.
struct UrdfBody {
  std::string name;
  std::vector<Geometry> collisions, visuals;
  Inertial inertial;
};
UrdfBody load_urdf_body(const std::string& file);

}  // namespace densereward
