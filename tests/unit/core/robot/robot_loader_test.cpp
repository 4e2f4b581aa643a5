// URDF -> RobotSpec: meshes through assimp, and one clear error per kind of bad robot.
#include "core/robot/robot_loader.h"

#include <gtest/gtest.h>

#include <set>

#include "core/common/errors.h"
#include "core/robot/mesh_loader.h"

namespace densereward {
namespace {

const std::string kDir = std::string(DR_SOURCE_DIR) + "/tests/fixtures/robots/";

RobotOptions two_link(const std::string& file = "two_link.urdf") {
  RobotOptions o;
  o.urdf = kDir + file;
  o.ee_link = "tip";
  o.home = {0.1, -0.2};
  return o;
}

std::string error_of(const RobotOptions& o) {
  try {
    load_robot(o);
  } catch (const ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a ConfigError";
  return "";
}

TEST(RobotLoader, ReadsLinksJointsAndMeshes) {
  const RobotSpec s = load_robot(two_link());
  EXPECT_EQ(s.base_link, "base");
  ASSERT_EQ(s.links.size(), 4u);
  EXPECT_EQ(s.arm_joints, (std::vector<std::string>{"j1", "j2"}));
  const LinkSpec& upper = s.links[1].name == "upper" ? s.links[1] : s.links[2];
  ASSERT_EQ(upper.visuals.size(), 1u);
  ASSERT_EQ(upper.visuals[0].type, Geometry::Type::kMesh);
  EXPECT_EQ(upper.visuals[0].mesh->faces.size(), 12u);
  // scale="2 2 2" on a 4 cm cube
  float max_x = 0;
  for (const auto& v : upper.visuals[0].mesh->vertices) max_x = std::max(max_x, v.x());
  EXPECT_FLOAT_EQ(max_x, 0.04f);
  EXPECT_EQ(upper.collisions.at(0).mesh->faces.size(), 12u);
}

TEST(RobotLoader, DefaultPandaHasSevenArmJointsAndAGripper) {
  RobotOptions o;
  o.urdf = std::string(DR_SOURCE_DIR) + "/configs/robots/panda.urdf";
  o.ee_link = "panda_tcp";
  o.finger_joints = {"panda_finger_joint1"};
  o.home = {0, -0.785, 0, -2.356, 0, 1.571, 0.785};
  const RobotSpec s = load_robot(o);
  EXPECT_EQ(s.arm_joints.size(), 7u);
  EXPECT_EQ(s.arm_joints.front(), "panda_joint1");
  double mass = 0;
  for (const auto& l : s.links) mass += l.inertial.mass;
  EXPECT_NEAR(mass, 2.9 + 4.970684 + 0.646926 + 3.228604 + 3.587895 + 1.225946 + 1.666555 + 0.735522 +
                        0.73 + 0.1, 1e-6);
}

// A cube wound inwards is loaded wound outwards, like the same cube wound right; an open mesh
// (one face of it) keeps its winding.
TEST(MeshLoader, FacesWoundInwardsAreTurnedOutwards) {
  const auto volume = [](const TriangleMesh& m) {
    double v = 0;
    for (const Eigen::Vector3i& f : m.faces)
      v += m.vertices[f[0]].cast<double>().dot(m.vertices[f[1]].cast<double>().cross(m.vertices[f[2]].cast<double>())) / 6;
    return v;
  };
  const auto inward = load_mesh(kDir + "meshes/cube_inward.obj", Vec3::Ones(), "test");
  const auto outward = load_mesh(kDir + "meshes/cube.obj", Vec3::Ones(), "test");
  EXPECT_NEAR(volume(*outward), 0.04 * 0.04 * 0.04, 1e-9);
  EXPECT_NEAR(volume(*inward), 0.04 * 0.04 * 0.04, 1e-9);
  TriangleMesh open = *inward;
  open.faces.resize(2);
  const Eigen::Vector3i first = open.faces[0];
  EXPECT_EQ(orient_faces(open).turned, 0);
  EXPECT_EQ(open.faces[0], first);
  // Three faces wound against their neighbours: consistent (no edge run twice the same way, which
  // MuJoCo refuses) and outwards.
  const auto mixed = load_mesh(kDir + "meshes/cube_mixed.obj", Vec3::Ones(), "test");
  ASSERT_EQ(mixed->faces.size(), 12u);
  std::set<std::pair<int, int>> directed;
  for (const Eigen::Vector3i& f : mixed->faces)
    for (int k = 0; k < 3; ++k) EXPECT_TRUE(directed.insert({f[k], f[(k + 1) % 3]}).second);
  EXPECT_NEAR(volume(*mixed), 0.04 * 0.04 * 0.04, 1e-9);
  // A fourth face on an edge two faces already share cannot agree with both: it is dropped.
  TriangleMesh fin = *outward;
  fin.vertices.emplace_back(0.0f, 0.0f, 0.1f);
  fin.faces.emplace_back(fin.faces[2][0], fin.faces[2][1], static_cast<int>(fin.vertices.size()) - 1);
  EXPECT_EQ(orient_faces(fin).dropped, 1);
  EXPECT_EQ(fin.faces.size(), 12u);
}

// A Collada mesh's vertices as written, whatever up axis it declares (ROS meshes say Z_UP; assimp
// would turn them Y-up); a file that says it is Y-up is known as such.
TEST(MeshLoader, ColladaVerticesAreReadAsWrittenWhateverTheirUpAxis) {
  for (const char* file : {"meshes/tall_box_z_up.dae", "meshes/tall_box_y_up.dae"}) {
    const auto m = load_mesh(kDir + file, Vec3::Ones(), "test");
    Eigen::AlignedBox3f box;
    for (const auto& v : m->vertices) box.extend(v);
    EXPECT_NEAR(box.sizes().z(), 0.06f, 1e-6f) << file;
    EXPECT_NEAR(box.sizes().y(), 0.02f, 1e-6f) << file;
  }
  EXPECT_FALSE(declared_y_up(kDir + "meshes/tall_box_z_up.dae"));
  EXPECT_TRUE(declared_y_up(kDir + "meshes/tall_box_y_up.dae"));
  EXPECT_TRUE(declared_y_up("anything.glb"));
  EXPECT_FALSE(declared_y_up(kDir + "meshes/cube.obj"));
}

TEST(RobotLoader, Errors) {
  EXPECT_NE(error_of(two_link("no_such.urdf")).find("no_such.urdf' does not exist"), std::string::npos);
  EXPECT_NE(error_of(two_link("truncated.urdf")).find("truncated.urdf' does not parse"), std::string::npos);
  EXPECT_NE(error_of(two_link("mjcf_arm.xml"))
                .find("mjcf_arm.xml' is an MJCF (MuJoCo XML) model, not a URDF: give it as robot.mjcf"),
            std::string::npos) << error_of(two_link("mjcf_arm.xml"));
  // A lead byte of UTF-8 without its continuation (TinyXML would read past the text's end).
  RobotOptions bytes = two_link();
  bytes.urdf = std::string(DR_SOURCE_DIR) + "/tests/fuzz/regressions/urdf/invalid_utf8_overread.urdf";
  EXPECT_NE(error_of(bytes).find("is not UTF-8 text (byte "), std::string::npos) << error_of(bytes);
  const std::string missing = error_of(two_link("missing_mesh.urdf"));
  EXPECT_NE(missing.find("mesh 'meshes/nope.stl' (link 'upper') does not exist: looked for "), std::string::npos) << missing;
  const std::string bad = error_of(two_link("bad_mesh.urdf"));
  EXPECT_NE(bad.find("garbage.stl' (link 'upper') cannot be read"), std::string::npos) << bad;

  RobotOptions o = two_link();
  o.ee_link = "hand";
  EXPECT_NE(error_of(o).find("has no link 'hand' (robot.ee_link); links: base, upper, side, tip"),
            std::string::npos) << error_of(o);
  o = two_link();
  o.arm_joints = {"j1", "js"};
  EXPECT_NE(error_of(o).find("joint 'js' is not on the path from 'base' to 'tip'"), std::string::npos);
  o = two_link();
  o.home = {0.0};
  EXPECT_NE(error_of(o).find("robot.home has 1 values but the arm"), std::string::npos);
  o = two_link();
  o.home = {0.0, 2.0};
  EXPECT_NE(error_of(o).find("robot.home[1] = 2.000000 is outside the limits of joint 'j2'"), std::string::npos);
  o = two_link();
  o.finger_joints = {"j1"};
  EXPECT_NE(error_of(o).find("joint 'j1'"), std::string::npos);
  EXPECT_NE(error_of(o).find("is not prismatic"), std::string::npos);
}

}  // namespace
}  // namespace densereward
