// robosuite demonstrations in: the file read, its model turned into MuJoCo 2.2's with the recording
// machine's asset paths found again, every state replayed into the product's robot model, and the
// hand, fingers and object where robosuite's own simulation (MuJoCo 3.3.7) put them, to 1e-9 m;
// the first finger contact and the object leaving its support for good within 2 frames of what
// robosuite's state shows; 20 Lift and 20 PickPlaceCan demos. The demonstrations are recorded by robosuite itself (the fixture
// tests/integration/demos/record_robosuite_demos.sh); bad files are made here.
#include "core/demos/robosuite_demos.h"

#include <H5Cpp.h>
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "core/common/errors.h"
#include "core/kinematics/robot_kinematics.h"
#include "core/robot/mjcf_robot.h"
#include "demo_fixture.h"

namespace fs = std::filesystem;

namespace densereward {
namespace {

using testing::config_error_of;
using testing::fixture_line;

Eigen::MatrixXd read_reference(const H5::Group& g, const std::string& name) {
  const H5::DataSet d = g.openDataSet(name);
  hsize_t dims[3] = {1, 1, 1};
  const int n = d.getSpace().getSimpleExtentDims(dims);
  std::vector<double> v(static_cast<size_t>(dims[0] * (n > 1 ? dims[1] : 1) * (n > 2 ? dims[2] : 1)));
  d.read(v.data(), H5::PredType::NATIVE_DOUBLE);
  const auto cols = static_cast<Eigen::Index>(v.size() / dims[0]);
  return Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      v.data(), static_cast<Eigen::Index>(dims[0]), cols);
}

int first(const Eigen::VectorXd& flags, bool value) {
  for (Eigen::Index i = 0; i < flags.size(); ++i)
    if ((flags[i] > 0.5) == value) return static_cast<int>(i);
  return -1;
}

// The frame after the last set flag: when the cube leaves the table for good (while the hand closes,
// robosuite's soft contacts press it into the table and lose the contact now and then).
int after_last(const Eigen::VectorXd& flags) {
  for (Eigen::Index i = flags.size() - 1; i >= 0; --i)
    if (flags[i] > 0.5) return static_cast<int>(i) + 1;
  return 0;
}

// One file of recorded demos (`env`: its folder) replayed and compared; returns how many demos of
// the file have their first contact and their lift-off within 2 frames of robosuite's.
void replay_and_compare(const std::string& env, const std::string& robosuite_env, const std::string& object,
                        const std::string& support) {
  const std::string dir = fixture_line(DR_ROBOSUITE_DEMOS_FILE) + "/" + env;
  const std::string assets = fixture_line(DR_ROBOSUITE_ASSETS_FILE);
  const RobosuiteDemoFile file(dir + "/demo.hdf5");
  EXPECT_EQ(file.env(), robosuite_env);
  ASSERT_EQ(file.demos().size(), 20u);
  EXPECT_EQ(file.demos()[1], "demo_2");  // number order, not h5py's (demo_10 after demo_1)
  H5::H5File ref_file(dir + "/reference.hdf5", H5F_ACC_RDONLY);
  const std::vector<std::string> fingers = {"gripper0_right_finger_joint1", "gripper0_right_finger_joint2"};
  int contact_within = 0, lift_within = 0;
  for (const std::string& name : file.demos()) {
    const RobosuiteDemo demo = file.read(name);
    EXPECT_EQ(demo.actions.cols(), 7);
    // As if recorded on another machine: every asset path elsewhere, found again under --assets.
    std::string moved = demo.model_xml;
    const std::string installed = moved.substr(0, moved.find("robosuite/models/assets/"));
    ASSERT_NE(installed.size(), moved.size());
    const std::string from = installed.substr(installed.rfind('"') + 1);
    for (size_t at = moved.find(from); at != std::string::npos; at = moved.find(from, at))
      moved.replace(at, from.size(), "/recording/machine/site-packages/");
    const Mujoco22Mjcf xml = mjcf_for_mujoco22(moved, {assets}, name);
    EXPECT_GE(xml.changes.size(), 2u);  // robosuite writes colorspace and light type, MuJoCo 3's
    DemoReplay replay(xml.xml, name);
    ASSERT_EQ(replay.state_width(), demo.states.cols());
    // The product's robot model of the scene's robot, as every engine gets it.
    RobotSpec robot = mjcf_robot_subtree(replay.model(), "robot0_base", fingers, name);
    robot.ee_link = "gripper0_right_eef";
    robot.finger_joints = fingers;
    for (int i = 1; i <= 7; ++i) robot.arm_joints.push_back("robot0_joint" + std::to_string(i));
    const RobotKinematics kin(robot);
    const H5::Group ref = ref_file.openGroup(name);
    const Eigen::MatrixXd eef = read_reference(ref, "eef_pos"), finger_pos = read_reference(ref, "finger_pos"),
                          object_pos = read_reference(ref, "object_pos");
    const Eigen::MatrixXd contact = read_reference(ref, "finger_contact"), on_table = read_reference(ref, "object_on_table");
    ASSERT_EQ(eef.rows(), demo.states.rows());
    Eigen::VectorXd our_contact(demo.states.rows()), our_table(demo.states.rows());
    double worst = 0;
    for (Eigen::Index t = 0; t < demo.states.rows(); ++t) {
      replay.set_state(demo.states.row(t).transpose());
      VecX q(7);
      for (int i = 0; i < 7; ++i) q[i] = replay.joint_position(robot.arm_joints[static_cast<size_t>(i)]);
      // Each finger from its own joint (robosuite drives them apart, not coupled); both open
      // positive in the robot model (the right one's range is negated).
      const double opening = replay.joint_position(fingers[0]);
      std::vector<Pose> links = kin.link_poses(q, opening);
      auto link = [&](const std::string& n) -> const Pose& {
        for (size_t i = 0; i < robot.links.size(); ++i)
          if (robot.links[i].name == n) return links[i];
        throw std::runtime_error("no link " + n);
      };
      const double e1 = (kin.ee_pose(q).translation() - eef.row(t).transpose()).norm();
      const double e2 = (link("gripper0_right_leftfinger").translation() - finger_pos.block<1, 3>(t, 0).transpose()).norm();
      const double e3 = (replay.body_pose(object).translation() - object_pos.row(t).transpose()).norm();
      worst = std::max({worst, e1, e2, e3});
      links = kin.link_poses(q, -replay.joint_position(fingers[1]));
      worst = std::max(worst, (link("gripper0_right_rightfinger").translation() - finger_pos.block<1, 3>(t, 3).transpose()).norm());
      // A finger (its pad included) on the object, as robosuite's finger geoms are.
      our_contact[t] = replay.touching("gripper0_right_leftfinger", object, true) ||
                               replay.touching("gripper0_right_rightfinger", object, true)
                           ? 1
                           : 0;
      our_table[t] = replay.touching(support, object) ? 1 : 0;
    }
    EXPECT_LT(worst, 1e-9) << name;
    const int ref_contact = first(contact.col(0), true), ref_lift = after_last(on_table.col(0));
    const int our_first = first(our_contact, true), our_lift = after_last(our_table);
    ASSERT_GE(ref_contact, 0) << name;
    contact_within += std::abs(our_first - ref_contact) <= 2 ? 1 : 0;
    lift_within += ref_lift > 0 && ref_lift < on_table.rows() && std::abs(our_lift - ref_lift) <= 2 ? 1 : 0;
  }
  EXPECT_EQ(contact_within, 20) << env;
  EXPECT_EQ(lift_within, 20) << env;
}

TEST(RobosuiteDemos, ReplayedStatesPutHandFingersAndObjectWhereRobosuiteDid) {
  replay_and_compare("lift", "Lift", "cube_main", "table");
  replay_and_compare("pickplacecan", "PickPlaceCan", "Can_main", "bin1");
}

// A robosuite-layout file with one demo, its parts given or left out.
std::string demo_file(const std::string& name, bool model_file, int states, int actions, int width = 4) {
  const std::string path = (fs::temp_directory_path() / ("robosuite_demos_test_" + name + ".hdf5")).string();
  H5::H5File f(path, H5F_ACC_TRUNC);
  H5::Group data = f.createGroup("data");
  H5::Group demo = data.createGroup("demo_1");
  H5::StrType str(H5::PredType::C_S1, H5T_VARIABLE);
  if (model_file) {
    const std::string xml = "<mujoco><worldbody><body name=\"b\"><joint type=\"slide\"/><geom size=\"0.1\"/></body></worldbody></mujoco>";
    demo.createAttribute("model_file", str, H5::DataSpace(H5S_SCALAR)).write(str, xml);
  }
  auto matrix = [&](const char* key, int rows, int cols) {
    const hsize_t dims[2] = {static_cast<hsize_t>(rows), static_cast<hsize_t>(cols)};
    std::vector<double> v(static_cast<size_t>(rows * cols), 0.5);
    demo.createDataSet(key, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(2, dims)).write(v.data(), H5::PredType::NATIVE_DOUBLE);
  };
  matrix("states", states, width);
  matrix("actions", actions, 7);
  return path;
}

TEST(RobosuiteDemos, BadFilesAreRefusedNamingTheDemo) {
  const std::string no_model = demo_file("no_model", false, 3, 3);
  EXPECT_NE(config_error_of([&] { (void)RobosuiteDemoFile(no_model).read("demo_1"); })
                .find("data/demo_1 has no model_file attribute"),
            std::string::npos);
  const std::string uneven = demo_file("uneven", true, 3, 4);
  EXPECT_NE(config_error_of([&] { (void)RobosuiteDemoFile(uneven).read("demo_1"); }).find("data/demo_1: 3 states but 4 actions"),
            std::string::npos);
  // A state of the wrong width for its model: 1 + nq + nv = 3 here.
  const std::string wide = demo_file("wide", true, 2, 2, 5);
  const RobosuiteDemo demo = RobosuiteDemoFile(wide).read("demo_1");
  DemoReplay replay(mjcf_for_mujoco22(demo.model_xml, {}, "demo_1").xml, "demo_1");
  EXPECT_NE(config_error_of([&] { replay.set_state(demo.states.row(0).transpose()); })
                .find("demo_1: a state has 5 values but its model has 1 + nq + nv = 1 + 1 + 1 = 3"),
            std::string::npos);
  EXPECT_NE(config_error_of([&] { (void)replay.body_pose("cube_main"); }).find("its model has no body named 'cube_main'"),
            std::string::npos);
  EXPECT_NE(config_error_of([&] { (void)RobosuiteDemoFile("/nonexistent/demo.hdf5"); }).find("does not exist"), std::string::npos);
}

TEST(RobosuiteDemos, Mujoco3AttributesAndForeignAssetPathsAreTurnedInto22s) {
  const std::string assets = fixture_line(DR_ROBOSUITE_ASSETS_FILE);
  const std::string xml = R"(<mujoco><asset>
  <texture name="t" type="2d" builtin="flat" width="8" height="8" colorspace="sRGB"/>
  <mesh name="m" file="/home/someone/venv/robosuite/models/assets/robots/panda/meshes/link0.stl"/>
  </asset><worldbody><light type="directional" dir="0 0 -1"/><body name="b"><geom type="mesh" mesh="m"/></body></worldbody></mujoco>)";
  const Mujoco22Mjcf out = mjcf_for_mujoco22(xml, {assets}, "demo_4");
  EXPECT_EQ(out.changes.size(), 2u);  // colorspace and the light type (a path found again is not a change)
  EXPECT_EQ(out.xml.find("colorspace"), std::string::npos);
  EXPECT_NE(out.xml.find("directional=\"true\""), std::string::npos);
  EXPECT_NE(out.xml.find(assets + "/robots/panda/meshes/link0.stl"), std::string::npos);
  DemoReplay compiled(out.xml, "demo_4");  // MuJoCo 2.2 takes it
  EXPECT_EQ(compiled.state_width(), 1);
  // A file found nowhere: the first one named, with where it was looked for.
  std::string missing = xml;
  missing.replace(missing.find("link0.stl"), 9, "link99.stl");
  const std::string msg = config_error_of([&] { (void)mjcf_for_mujoco22(missing, {assets}, "demo_4"); });
  EXPECT_NE(msg.find("demo_4: mesh 'm' (line 3) names '/home/someone/venv/robosuite/models/assets/robots/panda/meshes/link99.stl', "
                     "which is not here nor under " + assets),
            std::string::npos) << msg;
  EXPECT_NE(config_error_of([&] { (void)mjcf_for_mujoco22("<mujoco><worldbody>", {}, "demo_5"); }).find("demo_5: the model's MJCF does not parse"),
            std::string::npos);
}

// A replay's data is made smaller than robosuite's <size njmax="5000" nconmax="5000"/> asks, and
// made again at the model's own size when a state fills it: 40 balls in one place touch in 780
// pairs, one contact each, more than the small room holds (and 3,120 constraint rows, fewer than
// the model's own room), and the replay finds every contact MuJoCo finds at full size.
TEST(RobosuiteDemos, ACrowdedStateGetsTheRoomItsModelAsksFor) {
  std::string xml = R"(<mujoco><size njmax="5000" nconmax="5000"/><worldbody>)";
  const int balls = 40;
  for (int i = 0; i < balls; ++i)
    xml += "<body name=\"b" + std::to_string(i) + "\" pos=\"0 0 " + std::to_string(0.001 * i) +
           "\"><freejoint/><geom type=\"sphere\" size=\"0.05\"/></body>";
  xml += "</worldbody></mujoco>";
  DemoReplay replay(xml, "crowded");
  EXPECT_LT(replay.model()->njmax, 5000) << "made smaller than robosuite asks";
  // The reference: the same model and state at the model's own size.
  char error[1000] = {0};
  mjVFS vfs;
  mj_defaultVFS(&vfs);
  ASSERT_EQ(mj_makeEmptyFileVFS(&vfs, "crowded.xml", static_cast<int>(xml.size())), 0);
  std::memcpy(vfs.filedata[mj_findFileVFS(&vfs, "crowded.xml")], xml.data(), xml.size());
  mjModel* m = mj_loadXML("crowded.xml", &vfs, error, sizeof(error));
  mj_deleteVFS(&vfs);
  ASSERT_NE(m, nullptr) << error;
  mjData* d = mj_makeData(m);
  mj_forward(m, d);
  const int full = d->ncon;
  Eigen::VectorXd row = Eigen::VectorXd::Zero(replay.state_width());
  std::copy(m->qpos0, m->qpos0 + m->nq, row.data() + 1);
  mj_deleteData(d);
  mj_deleteModel(m);
  ASSERT_GT(full, 500) << "the state must overflow the replay's first room";
  replay.set_state(row);
  EXPECT_EQ(replay.model()->njmax, 5000);
  EXPECT_EQ(replay.model()->nconmax, 5000);
  size_t contacts = 0;
  for (int i = 0; i < balls; ++i)
    for (int j = i + 1; j < balls; ++j)
      if (replay.touching("b" + std::to_string(i), "b" + std::to_string(j))) ++contacts;
  EXPECT_EQ(contacts, static_cast<size_t>(balls * (balls - 1) / 2)) << "every pair touches, none cut";
  EXPECT_EQ(replay.contacts().size(), static_cast<size_t>(full));
}

}  // namespace
}  // namespace densereward
