// An arm described in MJCF (robosuite, MuJoCo Menagerie, LIBERO) turned into the SDK's RobotSpec,
// the one robot model every engine, the planner's scene and the renderer use. The file is compiled
// by MuJoCo's own compiler (mj_loadXML: includes, defaults, classes, mesh scaling and centring,
// angle units, frames all as MuJoCo reads them), and the compiled model is read back:
//
// - every body below the worldbody's one robot body is a link, named as the body; a body with one
//   hinge or slide joint joins its parent by that joint, a body without joints by a fixed joint
//   (named "<body>_fixed"). The link frame sits at the joint's anchor (the SDK's joints turn about
//   their child link's origin, as URDF's do); the body's geoms and inertia are moved with it.
// - geoms that can touch anything (contype or conaffinity nonzero) are the link's collision
//   geometry, the others its visuals (robosuite's group-1 meshes), coloured by their material.
// - a joint's limits, damping and friction loss are the model's; its effort limit is the force
//   range of the actuator that drives it (or its control range times the gear, for a motor). The
//   engines drive the arm with the product's own joint controller and the fingers with their
//   position servos, as they do a URDF robot.
// - an equality constraint that couples two joints linearly becomes a mimic joint; any other
//   equality (connect, weld, a tendon's), an actuator on a tendon or site, a ball or free joint, a
//   body with several joints and an unlimited slide joint are refused by name: the RobotSpec is a
//   tree of single-axis joints and cannot hold them.
// - a gripper in its own file (robosuite's way) is compiled alone and its root body fixed to a body
//   or site of the arm.
// - a finger slide joint whose range is negative (robosuite's right finger: [-0.04, 0]) gets its
//   axis and range negated, so that, as for every finger the product drives, a larger value opens
//   the hand; the link poses are unchanged for every opening.
//
// MuJoCo 2.2 refuses MJCF written for MuJoCo 3 that uses attributes it does not know; its message
// names the attribute, the element and the line, and is passed on with the file's name.
#pragma once

#include <string>
#include <vector>

#include "densereward/world.h"

struct mjModel_;  // MuJoCo's compiled model (mujoco/mjmodel.h)

namespace densereward {

struct MjcfRobotFiles {
  std::string arm;                         // the arm's MJCF
  std::string gripper;                     // the gripper's MJCF, or empty (the arm file has it)
  std::string attach;                      // the arm's body or site the gripper is fixed to
  std::vector<std::string> finger_joints;  // the gripper's finger joints (for the sign rule above)
};

// The links and joints (base_link, name and source set); the robot: section's ee_link, arm and
// finger joints and home are applied by the caller. Throws ConfigError naming the file and the
// element.
RobotSpec load_mjcf_robot_tree(const MjcfRobotFiles& files);

// The robot of a compiled scene (a robosuite demonstration's model): body `root` and every body
// below it, read as above; base_pose is the root's pose in the scene. `what` names the model in
// errors and becomes the spec's source.
// MuJoCo's error handler made to throw std::runtime_error (its default prints and exits the
// process) when no handler is installed yet; the physics plugins install one of the same kind.
void install_mujoco_error_handler();

// One body of a compiled scene (an object, the table): its geoms in the body frame, split as a
// link's are, and its inertia. ConfigError naming `what` and the body when the model has none.
struct MjcfBody {
  std::vector<Geometry> collisions, visuals;
  Inertial inertial;
};
MjcfBody mjcf_body(const mjModel_* model, const std::string& body, const std::string& what);

RobotSpec mjcf_robot_subtree(const mjModel_* model, const std::string& root, const std::vector<std::string>& fingers,
                             const std::string& what);

}  // namespace densereward
