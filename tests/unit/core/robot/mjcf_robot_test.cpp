// MJCF -> RobotSpec: the link poses the product computes (RobotKinematics, which every engine, the
// planner and the renderer share) against MuJoCo's own forward kinematics of the same file, on
// random joint vectors; robosuite's Panda with its gripper attached as robosuite attaches it; and
// one clear refusal per kind of MJCF the robot model cannot hold.
#include "core/robot/mjcf_robot.h"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "core/common/errors.h"
#include "core/kinematics/robot_kinematics.h"
#include "core/robot/robot_loader.h"

namespace fs = std::filesystem;

namespace densereward {
namespace {

struct Model {
  explicit Model(const std::string& file) {
    char error[1000] = {0};
    m = mj_loadXML(file.c_str(), nullptr, error, sizeof(error));
    if (m == nullptr) throw std::runtime_error(error);
    d = mj_makeData(m);
  }
  ~Model() {
    mj_deleteData(d);
    mj_deleteModel(m);
  }
  Model(const Model&) = delete;
  Model& operator=(const Model&) = delete;
  // The world pose of body `name` after mj_kinematics at the qpos set.
  [[nodiscard]] Pose body(const std::string& name) const {
    const int b = mj_name2id(m, mjOBJ_BODY, name.c_str());
    if (b < 0) throw std::runtime_error("no body " + name);
    Pose p = Pose::Identity();
    p.linear() = Quat(d->xquat[4 * b], d->xquat[4 * b + 1], d->xquat[4 * b + 2], d->xquat[4 * b + 3]).toRotationMatrix();
    p.translation() = Vec3(d->xpos[3 * b], d->xpos[3 * b + 1], d->xpos[3 * b + 2]);
    return p;
  }
  void set(const std::string& joint, double value) const {
    const int j = mj_name2id(m, mjOBJ_JOINT, joint.c_str());
    if (j < 0) throw std::runtime_error("no joint " + joint);
    d->qpos[m->jnt_qposadr[j]] = value;
  }
  mjModel* m = nullptr;
  mjData* d = nullptr;
};

std::string write(const std::string& name, const std::string& xml) {
  const fs::path dir = fs::temp_directory_path() / ("mjcf_robot_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path file = dir / name;
  std::ofstream(file) << xml;
  return file.string();
}

std::string error_of(const MjcfRobotFiles& files) {
  try {
    (void)load_mjcf_robot_tree(files);
  } catch (const ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a ConfigError for " << files.arm;
  return "";
}

const Pose& link_pose(const RobotSpec& s, const std::vector<Pose>& poses, const std::string& name) {
  for (size_t i = 0; i < s.links.size(); ++i)
    if (s.links[i].name == name) return poses[i];
  throw std::runtime_error("no link " + name);
}

// The link frame sits at the joint's anchor; MuJoCo's body frame at the body's origin.
void expect_same_frame(const Pose& link, const Pose& body, const Vec3& anchor, const std::string& what) {
  EXPECT_LT((link.translation() - body * anchor).norm(), 1e-9) << what;
  EXPECT_LT((link.linear() - body.linear()).norm(), 1e-9) << what;
}

// An arm whose joints sit off their bodies' origins, one continuous, a motor with a gear, a finger
// slide joint with a negative range and a second finger coupled to it by an equality constraint.
constexpr const char* kArm = R"(<mujoco model="offset_arm">
  <compiler angle="degree" autolimits="true"/>
  <worldbody>
    <body name="base" pos="0.1 0 0.05" euler="0 0 30">
      <geom type="cylinder" size="0.05 0.05"/>
      <body name="upper" pos="0 0 0.1" euler="10 20 0">
        <joint name="j1" axis="0 0 1" pos="0.02 0 -0.01" range="-120 120" damping="0.5"/>
        <inertial pos="0 0 0.1" quat="0.9 0.1 0.3 0" mass="1.5" diaginertia="0.02 0.03 0.04"/>
        <geom type="capsule" fromto="0 0 0 0 0 0.2" size="0.03"/>
        <geom type="box" size="0.01 0.01 0.01" contype="0" conaffinity="0" rgba="1 0 0 1"/>
        <body name="fore" pos="0 0 0.2" quat="0.7 0.7 0 0">
          <joint name="j2" axis="0 1 1" pos="0 0.03 0"/>
          <geom type="box" size="0.02 0.02 0.1" pos="0 0 0.1"/>
          <body name="hand" pos="0 0 0.2">
            <geom type="sphere" size="0.02"/>
            <body name="tcp" pos="0 0 0.05"/>
            <body name="left" pos="0 0.01 0.03">
              <joint name="f1" type="slide" axis="0 1 0" range="-0.04 0" pos="0 0.005 0"/>
              <geom type="box" size="0.005 0.005 0.02"/>
              <body name="left_pad" pos="0 0 0.02"><geom type="box" size="0.004 0.002 0.008"/></body>
            </body>
            <body name="right" pos="0 -0.01 0.03">
              <joint name="f2" type="slide" axis="0 1 0" range="0 0.04"/>
              <geom type="box" size="0.005 0.005 0.02"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <equality><joint joint1="f2" joint2="f1" polycoef="0 -1 0 0 0"/></equality>
  <actuator>
    <motor joint="j1" gear="3" ctrllimited="true" ctrlrange="-20 20"/>
    <position joint="f1" kp="100" forcelimited="true" forcerange="-15 15"/>
  </actuator>
</mujoco>)";

TEST(MjcfRobot, LinkPosesMatchMujocosForwardKinematics) {
  const std::string file = write("arm.xml", kArm);
  RobotOptions o;
  o.mjcf = file;
  o.ee_link = "tcp";
  o.finger_joints = {"f1"};
  o.home = {0, 0};
  const RobotSpec s = load_robot(o);
  EXPECT_EQ(s.name, "offset_arm");
  EXPECT_EQ(s.base_link, "base");
  EXPECT_EQ(s.arm_joints, (std::vector<std::string>{"j1", "j2"}));
  const auto joint = [&](const std::string& n) -> const JointSpec& {
    for (const auto& j : s.joints)
      if (j.name == n) return j;
    throw std::runtime_error("no joint " + n);
  };
  EXPECT_EQ(joint("j1").type, JointSpec::Type::kRevolute);
  EXPECT_NEAR(joint("j1").upper, 120 * M_PI / 180, 1e-12);  // degrees compiled as MuJoCo compiles them
  EXPECT_DOUBLE_EQ(joint("j1").damping, 0.5);
  EXPECT_DOUBLE_EQ(joint("j1").effort_limit, 60.0);  // the motor: gear 3 x control 20
  EXPECT_EQ(joint("j2").type, JointSpec::Type::kContinuous);
  EXPECT_EQ(joint("tcp_fixed").type, JointSpec::Type::kFixed);
  // The finger's negative range is turned into an opening-positive one; f2 follows f1 reversed.
  EXPECT_DOUBLE_EQ(joint("f1").lower, 0.0);
  EXPECT_DOUBLE_EQ(joint("f1").upper, 0.04);
  EXPECT_DOUBLE_EQ(joint("f1").effort_limit, 15.0);
  EXPECT_EQ(joint("f2").mimic_joint, "f1");
  EXPECT_DOUBLE_EQ(joint("f2").mimic_multiplier, 1.0);  // f2 = -f1 in the file, whose f1 is negated
  EXPECT_DOUBLE_EQ(joint("f2").lower, 0.0);
  // Collision and visual geometry kept apart.
  const LinkSpec& upper = s.links[1];
  ASSERT_EQ(upper.name, "upper");
  ASSERT_EQ(upper.collisions.size(), 1u);
  EXPECT_EQ(upper.collisions[0].type, Geometry::Type::kCapsule);
  ASSERT_EQ(upper.visuals.size(), 1u);
  EXPECT_EQ(upper.visuals[0].rgba, Eigen::Vector4f(1, 0, 0, 1));
  // The pad welded to the left finger is part of that finger.
  const auto parts = finger_parts(s);
  EXPECT_EQ(parts.at("left_pad"), "left");
  EXPECT_EQ(parts.at("right"), "right");
  EXPECT_EQ(parts.count("hand"), 0u);

  const RobotKinematics kin(s);
  Model ref(file);
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    VecX q(2);
    q << std::uniform_real_distribution<double>(-2.0, 2.0)(rng), std::uniform_real_distribution<double>(-3.0, 3.0)(rng);
    const double finger = std::uniform_real_distribution<double>(0.0, 0.04)(rng);
    const std::vector<Pose> poses = kin.link_poses(q, finger);
    ref.set("j1", q[0]);
    ref.set("j2", q[1]);
    ref.set("f1", -finger);  // the file's own sign
    ref.set("f2", finger);   // what its equality holds
    mj_kinematics(ref.m, ref.d);
    const std::string at = "trial " + std::to_string(trial);
    expect_same_frame(link_pose(s, poses, "base"), ref.body("base"), Vec3::Zero(), at + " base");
    expect_same_frame(link_pose(s, poses, "upper"), ref.body("upper"), Vec3(0.02, 0, -0.01), at + " upper");
    expect_same_frame(link_pose(s, poses, "fore"), ref.body("fore"), Vec3(0, 0.03, 0), at + " fore");
    expect_same_frame(link_pose(s, poses, "tcp"), ref.body("tcp"), Vec3::Zero(), at + " tcp");
    expect_same_frame(link_pose(s, poses, "left"), ref.body("left"), Vec3(0, 0.005, 0), at + " left finger");
    expect_same_frame(link_pose(s, poses, "left_pad"), ref.body("left_pad"), Vec3::Zero(), at + " left pad");
    expect_same_frame(link_pose(s, poses, "right"), ref.body("right"), Vec3::Zero(), at + " right finger");
    expect_same_frame(kin.ee_pose(q), ref.body("tcp"), Vec3::Zero(), at + " ee");
    // The centre of mass where MuJoCo has it.
    const int b = mj_name2id(ref.m, mjOBJ_BODY, "upper");
    const Vec3 com = link_pose(s, poses, "upper") * upper.inertial.com;
    EXPECT_LT((com - Vec3(ref.d->xipos[3 * b], ref.d->xipos[3 * b + 1], ref.d->xipos[3 * b + 2])).norm(), 1e-9) << at;
  }
  EXPECT_NEAR(upper.inertial.mass, 1.5, 1e-12);
  EXPECT_NEAR(upper.inertial.inertia.trace(), 0.09, 1e-12);
}

TEST(MjcfRobot, WhatTheRobotModelCannotHoldIsRefusedByName) {
  auto arm = [](const std::string& inside, const std::string& after = "") {
    return "<mujoco><worldbody><body name=\"base\"><geom size=\"0.05\"/><body name=\"b1\" pos=\"0 0 0.1\">" + inside +
           "<geom size=\"0.02\"/><body name=\"b2\" pos=\"0 0 0.1\"><joint name=\"j2\"/><geom size=\"0.01\"/></body>"
           "</body></body></worldbody>" +
           after + "</mujoco>";
  };
  const std::vector<std::pair<std::string, std::string>> cases = {
      {arm("<joint name=\"ball\" type=\"ball\"/>"), "joint 'ball' of body 'b1' is a ball joint"},
      {arm("<joint name=\"a\"/><joint name=\"b\" axis=\"1 0 0\"/>"), "body 'b1' has 2 joints"},
      {arm("<joint name=\"s\" type=\"slide\"/>"), "slide joint 's' has no range"},
      {arm("<joint name=\"j1\"/>", "<equality><connect name=\"loop\" body1=\"b2\" body2=\"base\" anchor=\"0 0 0\"/></equality>"),
       "equality constraint 'loop' (connect) closes a loop"},
      {arm("<joint name=\"j1\"/>", "<tendon><fixed name=\"t\"><joint joint=\"j1\" coef=\"1\"/><joint joint=\"j2\" coef=\"1\"/></fixed></tendon>"
                                   "<actuator><motor name=\"pull\" tendon=\"t\"/></actuator>"),
       "actuator 'pull' drives a tendon"},
      {arm("<joint name=\"j1\"/><geom name=\"egg\" type=\"ellipsoid\" size=\"0.01 0.02 0.03\"/>"),
       "geom 'egg' of body 'b1' is a ellipsoid"},
      {"<mujoco><worldbody><geom name=\"floor\" type=\"plane\" size=\"1 1 0.1\"/><body name=\"base\"><geom size=\"0.1\"/>"
       "</body></worldbody></mujoco>",
       "the worldbody has a geom of its own ('floor')"},
      {"<mujoco><worldbody><body name=\"a\"><geom size=\"0.1\"/></body><body name=\"b\"><geom size=\"0.1\"/></body>"
       "</worldbody></mujoco>",
       "must hold exactly one body, the robot's root, but holds 2 (a, b)"},
      {"<mujoco><worldbody><body name=\"a\"><freejoint/><geom size=\"0.1\"/></body></worldbody></mujoco>",
       "the root body 'a' has a joint"},
      // Written for MuJoCo 3: 2.2's compiler names the attribute or value, the element and the line.
      {"<mujoco>\n<option integrator=\"implicitfast\"/>\n<worldbody/></mujoco>", "invalid keyword: 'implicitfast'"},
      {"<mujoco>\n<asset>\n<texture name=\"t\" type=\"2d\" builtin=\"flat\" width=\"8\" height=\"8\" colorspace=\"linear\"/>"
       "</asset><worldbody/></mujoco>",
       "unrecognized attribute: 'colorspace'"},
  };
  int k = 0;
  for (const auto& [xml, want] : cases) {
    const std::string file = write("bad" + std::to_string(k++) + ".xml", xml);
    const std::string msg = error_of({file, "", "", {}});
    EXPECT_NE(msg.find(file), std::string::npos) << msg;
    EXPECT_NE(msg.find(want), std::string::npos) << "want '" << want << "' in: " << msg;
  }
  // The MuJoCo 3 attribute's element and line.
  const std::string msg = error_of({write("bad" + std::to_string(k - 1) + ".xml", cases.back().first), "", "", {}});
  EXPECT_NE(msg.find("Element 'texture', line 3"), std::string::npos) << msg;
  EXPECT_NE(msg.find("a later MuJoCo"), std::string::npos) << msg;
}

TEST(MjcfRobot, AGripperIsFixedToTheNamedBodyOrSite) {
  const std::string arm = write("two_part_arm.xml", R"(<mujoco model="a"><worldbody><body name="base">
    <geom size="0.05"/><body name="flange" pos="0 0 0.3"><joint name="j1" pos="0 0 -0.05"/><geom size="0.02"/>
    <site name="mount" pos="0 0 0.02" euler="0 0 90"/></body></body></worldbody></mujoco>)");
  const std::string gripper = write("two_part_gripper.xml", R"(<mujoco><compiler autolimits="true"/><worldbody>
    <body name="palm" pos="0 0 0.01"><geom type="box" size="0.02 0.04 0.01"/>
      <body name="finger" pos="0 0.02 0.03"><joint name="slide" type="slide" axis="0 1 0" range="0 0.03"/>
        <geom type="box" size="0.005 0.005 0.02"/></body></body></worldbody></mujoco>)");
  for (const std::string at : {"flange", "mount"}) {
    const RobotSpec s = load_mjcf_robot_tree({arm, gripper, at, {"slide"}});
    ASSERT_EQ(s.links.size(), 4u);
    EXPECT_EQ(s.links[2].name, "palm");
    // Tree order: the mount joint comes before the gripper's own joint.
    ASSERT_EQ(s.joints.size(), 3u);
    EXPECT_EQ(s.joints[1].name, "flange_to_palm");
    EXPECT_EQ(s.joints[1].parent, "flange");
    EXPECT_EQ(s.joints[2].name, "slide");
    // The flange link sits at its joint's anchor (5 cm below the body), the palm 1 cm above the
    // body (or the site's 2 cm, turned a quarter).
    const Vec3 expect = at == "flange" ? Vec3(0, 0, 0.06) : Vec3(0, 0, 0.08);
    EXPECT_LT((s.joints[1].origin.translation() - expect).norm(), 1e-9) << at;
    const double turn = Quat(s.joints[1].origin.linear()).angularDistance(Quat::Identity());
    EXPECT_NEAR(turn, at == "flange" ? 0.0 : M_PI / 2, 1e-9) << at;
  }
  EXPECT_NE(error_of({arm, gripper, "wrist", {}}).find("has no body or site named 'wrist'"), std::string::npos);
  EXPECT_NE(error_of({arm, gripper, "", {}}).find("robot.gripper_attach: name the body or site"), std::string::npos);
  EXPECT_NE(error_of({arm, arm, "flange", {}}).find("two bodies are named 'base'"), std::string::npos);
}

// robosuite's own Panda and gripper (fetched from its wheel by scripts/fetch_robosuite_assets.sh,
// which the test's fixture runs and whose answer it writes where DR_ROBOSUITE_ASSETS_FILE says).
std::string robosuite_assets() {
  std::ifstream in(DR_ROBOSUITE_ASSETS_FILE);
  std::string dir;
  std::getline(in, dir);
  if (dir.empty() || !fs::exists(dir + "/robots/panda/robot.xml"))
    throw std::runtime_error(std::string("robosuite's assets were not fetched (") + DR_ROBOSUITE_ASSETS_FILE + ")");
  return dir;
}

TEST(MjcfRobot, RobosuitesPandaWithItsGripperMatchesMujoco) {
  const std::string dir = robosuite_assets();
  RobotOptions o;
  o.mjcf = dir + "/robots/panda/robot.xml";
  o.gripper_mjcf = dir + "/grippers/panda_gripper.xml";
  o.gripper_attach = "right_hand";
  o.ee_link = "eef";
  o.finger_joints = {"finger_joint1", "finger_joint2"};
  o.home = {0, -0.785, 0, -2.356, 0, 1.571, 0.785};
  const RobotSpec s = load_robot(o);
  ASSERT_EQ(s.arm_joints.size(), 7u);
  EXPECT_EQ(s.arm_joints.front(), "joint1");
  int visual = 0, collision = 0;
  for (const LinkSpec& l : s.links) {
    visual += static_cast<int>(l.visuals.size());
    collision += static_cast<int>(l.collisions.size());
  }
  EXPECT_GT(visual, 50);  // robosuite's OBJ parts, drawn with their materials
  EXPECT_EQ(collision, 8 + 5);  // one STL per arm link; the hand, two fingers, two pads
  const RobotKinematics kin(s);
  EXPECT_NEAR(kin.max_opening(), 0.08, 1e-12);
  Model arm(o.mjcf), gripper(o.gripper_mjcf);
  std::mt19937 rng(11);
  for (int trial = 0; trial < 25; ++trial) {
    VecX q(7);
    for (int i = 0; i < 7; ++i)
      q[i] = std::uniform_real_distribution<double>(kin.lower_limits()[i], kin.upper_limits()[i])(rng);
    const double finger = std::uniform_real_distribution<double>(0.0, 0.04)(rng);
    const std::vector<Pose> poses = kin.link_poses(q, finger);
    for (int i = 0; i < 7; ++i) arm.set("joint" + std::to_string(i + 1), q[i]);
    gripper.set("finger_joint1", finger);
    gripper.set("finger_joint2", -finger);
    mj_kinematics(arm.m, arm.d);
    mj_kinematics(gripper.m, gripper.d);
    const std::string at = "trial " + std::to_string(trial);
    for (const std::string link : {"link1", "link4", "link7", "right_hand"})
      expect_same_frame(link_pose(s, poses, link), arm.body(link), Vec3::Zero(), at + " " + link);
    // robosuite puts the gripper's worldbody into right_hand: its bodies' poses are right_hand's
    // times their poses in the gripper's own file.
    const Pose hand = arm.body("right_hand");
    for (const std::string link : {"right_gripper", "eef", "leftfinger", "finger_joint1_tip", "rightfinger", "finger_joint2_tip"})
      expect_same_frame(link_pose(s, poses, link), hand * gripper.body(link), Vec3::Zero(), at + " " + link);
    expect_same_frame(kin.ee_pose(q), hand * gripper.body("eef"), Vec3::Zero(), at + " ee");
  }
}

}  // namespace
}  // namespace densereward
