// The object library (core/scene/object_library.h): enough distinct objects, all graspable; URDF
// and mesh objects as they are downloaded; clear errors for unknown names and bad entries.
#include "core/scene/object_library.h"

#include <gtest/gtest.h>

#include <fstream>

#include "unit/support/shipped_assets.h"
#include "core/common/errors.h"
#include "core/scene/scene_sampler.h"

namespace densereward {
namespace {

using testing::shipped_library;
using testing::shipped_panda;

TEST(ObjectLibrary, HasSixtyGraspableObjectsIncludingMeshes) {
  const auto names = shipped_library().object_names();
  EXPECT_GE(names.size(), 60u);
  int meshes = 0;
  for (const auto& n : names) {
    const LibraryItem& item = shipped_library().object(n, "test");
    EXPECT_GT(item.inertial.mass, 0) << n;
    EXPECT_LT(item.width, 0.075) << n << " does not fit the gripper";
    EXPECT_GT(item.top, item.bottom) << n;
    for (const auto& g : item.parts) meshes += g.type == Geometry::Type::kMesh;
    // Inertia is positive definite.
    EXPECT_GT(item.inertial.inertia.determinant(), 0) << n;
  }
  EXPECT_GE(meshes, 15);
  EXPECT_EQ(shipped_library().container("plate", "test").preposition, "on");
  EXPECT_EQ(shipped_library().object("soup_can", "test").display_name, "soup can");
}

TEST(ObjectLibrary, UnknownNamesListTheAvailableOnes) {
  try {
    (void)shipped_library().object("unicorn", "scene.objects");
    FAIL();
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind("scene.objects: no object named 'unicorn'", 0), 0u) << msg;
    EXPECT_NE(msg.find("available: apple, avocado, ball, banana"), std::string::npos) << msg;
  }
}

TEST(ObjectLibrary, BadEntriesNameFileAndLine) {
  const std::string path = ::testing::TempDir() + "bad_library.yaml";
  std::ofstream(path) << "objects:\n  thing:\n    mass: 1\n    parts:\n      - { shape: torus, radius: 1 }\n"
                         "containers:\n  bowl: { parts: [{ shape: box, size: [1, 1, 1] }] }\n";
  try {
    ObjectLibrary::load(path);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("bad_library.yaml:5:18: unknown shape 'torus'"), std::string::npos)
        << e.what();
  }
}

// A library of URDF objects (tests/fixtures/objects/), written beside the fixtures so that the
// `urdf:` paths are relative to the library as users write them.
ObjectLibrary urdf_library(const std::string& objects, const std::string& name) {
  const std::string path = std::string(DR_SOURCE_DIR) + "/tests/fixtures/objects/" + name;
  std::ofstream(path) << "objects:\n" << objects
                      << "containers:\n  tray: { urdf: solid_block.urdf }\n";
  struct Remove {
    std::string p;
    ~Remove() { std::remove(p.c_str()); }
  } remove{path};
  return ObjectLibrary::load(path);
}

TEST(ObjectLibrary, UrdfObjectsTakeCollisionVisualAndMassPropertiesFromTheUrdf) {
  const ObjectLibrary lib = urdf_library(
      "  block: { urdf: solid_block.urdf, rpy: [1.5708, 0, 0] }\n"
      "  heavy_block: { urdf: solid_block.urdf, mass: 0.3 }\n"
      "  two_link: { urdf: two_link_block.urdf, display_name: red block }\n",
      "urdf_objects_test_library.yaml");
  // Y-up block turned upright by rpy: 6 cm tall, resting from z = 0; the URDF's inertia, turned.
  const LibraryItem& block = lib.object("block", "test");
  EXPECT_NEAR(block.bottom, 0.0, 1e-4);
  EXPECT_NEAR(block.top, 0.06, 1e-4);
  EXPECT_NEAR(block.width, 0.04, 1e-4);
  EXPECT_NEAR(block.inertial.mass, 0.1, 1e-12);
  EXPECT_NEAR(block.inertial.com.z(), 0.03, 1e-4);
  EXPECT_NEAR(block.inertial.inertia(2, 2), 0.0000267, 1e-7);  // the long axis is now z
  EXPECT_NEAR(block.inertial.inertia(1, 1), 0.0000433, 1e-7);
  EXPECT_TRUE(block.visuals.empty());  // no visual geometry: its collision boxes are drawn
  // `mass` overrides the URDF's and scales its inertia.
  const LibraryItem& heavy = lib.object("heavy_block", "test");
  EXPECT_NEAR(heavy.inertial.mass, 0.3, 1e-12);
  EXPECT_NEAR(heavy.inertial.inertia(0, 0), 3 * 0.0000433, 1e-7);
  // Two links merged by the fixed joint; the visual sphere is drawn, the boxes collide; the
  // placeholder inertia is replaced by the geometry's, with a warning naming the file and why.
  const LibraryItem& two = lib.object("two_link", "test");
  ASSERT_EQ(two.parts.size(), 2u);
  ASSERT_EQ(two.visuals.size(), 1u);
  EXPECT_EQ(two.visuals[0].type, Geometry::Type::kSphere);
  EXPECT_EQ(two.display_name, "red block");
  EXPECT_NEAR(two.parts[1].origin.translation().z(), 0.07, 1e-9);
  EXPECT_NEAR(two.bottom, 0.02, 1e-9);  // the origin lies 2 cm below the geometry
  EXPECT_NEAR(two.top, 0.08, 1e-9);
  EXPECT_NEAR(two.inertial.mass, 0.2, 1e-12);
  EXPECT_LT(two.inertial.inertia.maxCoeff(), 1e-3);
  EXPECT_GT(two.inertial.inertia.determinant(), 0);
  ASSERT_EQ(lib.warnings().size(), 1u);
  EXPECT_NE(lib.warnings()[0].find("two_link_block.urdf' is not that of a 0.2 kg body"), std::string::npos)
      << lib.warnings()[0];
  EXPECT_NE(lib.warnings()[0].find("urdf_objects_test_library.yaml:4:"), std::string::npos) << lib.warnings()[0];
}

// A mesh whose file says it is Y-up lies on its side: the library says so and names the fix, unless
// the part is turned already.
TEST(ObjectLibrary, AYUpMeshIsWarnedOfWithTheRpyThatStandsItUp) {
  const std::string meshes = std::string(DR_SOURCE_DIR) + "/tests/fixtures/robots/meshes/";
  const ObjectLibrary lib = urdf_library(
      "  lying: { mass: 0.1, parts: [{ shape: mesh, file: " + meshes + "tall_box_y_up.dae }] }\n"
      "  turned: { mass: 0.1, parts: [{ shape: mesh, file: " + meshes + "tall_box_y_up.dae, rpy: [1.5708, 0, 0] }] }\n"
      "  z_up: { mass: 0.1, parts: [{ shape: mesh, file: " + meshes + "tall_box_z_up.dae }] }\n",
      "y_up_test_library.yaml");
  ASSERT_EQ(lib.warnings().size(), 1u);
  EXPECT_NE(lib.warnings()[0].find("y_up_test_library.yaml:2:"), std::string::npos) << lib.warnings()[0];
  EXPECT_NE(lib.warnings()[0].find("of 'lying' was modelled Y-up; objects stand along +z, so it lies on its side: "
                                   "give the part 'rpy: [1.5708, 0, 0]'"),
            std::string::npos)
      << lib.warnings()[0];
  // Turned by its rpy: the file's z (6 cm) now lies along y.
  EXPECT_NEAR(lib.object("turned", "test").top - lib.object("turned", "test").bottom, 0.02, 1e-4);
}

TEST(ObjectLibrary, UrdfObjectsThatCannotBeOneRigidBodyAreRefusedNamingTheFile) {
  auto error_of = [](const std::string& entry) {
    try {
      (void)urdf_library(entry, "urdf_objects_bad_test_library.yaml");
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string hinged = error_of("  door: { urdf: hinged.urdf, mass: 0.1 }\n");
  EXPECT_NE(hinged.find("hinged.urdf': joint 'hinge' moves; an object is one rigid body"), std::string::npos) << hinged;
  EXPECT_NE(hinged.find("urdf_objects_bad_test_library.yaml:2:"), std::string::npos) << hinged;
  const std::string missing = error_of("  ghost: { urdf: nowhere.urdf }\n");
  EXPECT_NE(missing.find("object URDF"), std::string::npos) << missing;
  EXPECT_NE(missing.find("nowhere.urdf' does not exist"), std::string::npos) << missing;
  const std::string both = error_of("  both: { urdf: solid_block.urdf, parts: [] }\n");
  EXPECT_NE(both.find("has both 'parts' and 'urdf'"), std::string::npos) << both;
  const std::string key = error_of("  odd: { urdf: solid_block.urdf, scale: 2 }\n");
  EXPECT_NE(key.find("unknown key 'scale' in 'odd'; valid keys: urdf, rpy, mass"), std::string::npos) << key;
}

TEST(SceneSampler, UrdfObjectsBecomeBodiesThatDrawTheirVisualGeometry) {
  const ObjectLibrary lib =
      urdf_library("  two_link: { urdf: two_link_block.urdf }\n", "urdf_objects_scene_test_library.yaml");
  SceneOptions o;
  o.objects = {"two_link"};
  o.containers = {"tray"};
  o.distractors = 0;
  const SceneInstance s = sample_scene(o, lib, shipped_panda(), 5);
  const BodySpec* object = nullptr;
  for (const BodySpec& b : s.bodies)
    if (b.name == "object") object = &b;
  ASSERT_NE(object, nullptr);
  EXPECT_EQ(object->geoms.size(), 2u);
  ASSERT_EQ(object->visuals.size(), 1u);
  EXPECT_EQ(object->visuals[0].name, "object");
  // Resting on the table from its lowest point, not its origin.
  EXPECT_NEAR(object->pose.translation().z() + 0.02, s.table_height, 2e-3);
}

}  // namespace
}  // namespace densereward
