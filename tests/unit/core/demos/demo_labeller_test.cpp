// A demonstration robosuite recorded (the fixture's first Lift and PickPlaceCan demos) labelled
// without a renderer: a frame per recorded state, the tracker's events in the order of a grasp,
// the label rising from 0 to the share its task allows, the task outcomes as notes. (The whole
// command, with cameras, against robosuite's own numbers: tests/integration/demos/label_robosuite.sh.)
#include "core/demos/demo_labeller.h"

#include <gtest/gtest.h>

#include <fstream>

#include "core/common/errors.h"
#include "demo_fixture.h"
#include "densereward/label.h"

namespace densereward {
namespace {

using testing::demos_dir;

LabelledDemo label_first(const std::string& env, const std::string& robosuite_env) {
  const std::string path = demos_dir() + "/" + env + "/demo.hdf5";
  const RobosuiteDemoFile file(path);
  DemoLabelOptions o;
  o.scene = robosuite_scene(robosuite_env);
  return label_demo(file.read("demo_1"), path, o);
}

TEST(DemoLabeller, ALiftDemoIsLabelledAsALift) {
  const LabelledDemo d = label_first("lift", "Lift");
  const EpisodeRecord& r = d.episode.record;
  ASSERT_GT(r.frames.size(), 50u);
  EXPECT_TRUE(d.success);
  EXPECT_EQ(r.source, "robosuite");
  EXPECT_EQ(r.frames.front().reward, 0.0);
  const auto contact = r.events.first("contact"), lift = r.events.first("lift_off");
  ASSERT_TRUE(contact && lift);
  EXPECT_LT(contact->frame, lift->frame);
  EXPECT_FALSE(r.events.first("release"));  // Lift ends with the cube in the hand
  // No container: the label stops at what Reach, Grasp and Lift are worth.
  const double top = r.frames.back().reward;
  EXPECT_GT(top, 0.3);
  EXPECT_LE(top, ProgressWeights{}.move_start + 1e-9);
  EXPECT_EQ(d.episode.notes.at("lift"), 1.0);
  EXPECT_EQ(d.episode.notes.at("placed"), 0.0);
  EXPECT_TRUE(d.episode.images.empty());  // no renderer, no images
  EXPECT_GE(d.changes.size(), 2u);
}

TEST(DemoLabeller, APickPlaceDemoIsLabelledToItsPlacement) {
  const LabelledDemo d = label_first("pickplacecan", "PickPlaceCan");
  const EpisodeRecord& r = d.episode.record;
  EXPECT_TRUE(d.success);
  const auto lift = r.events.first("lift_off"), release = r.events.first("release");
  ASSERT_TRUE(lift && release);
  EXPECT_LT(lift->frame, release->frame);
  EXPECT_GT(r.frames.back().reward, 0.9);
  EXPECT_EQ(d.episode.notes.at("placed"), 1.0);
  // The progress never falls while the can is carried and set down.
  for (size_t t = static_cast<size_t>(lift->frame) + 1; t < r.frames.size(); ++t)
    EXPECT_GE(r.frames[t].progress, r.frames[t - 1].progress - 0.05) << t;
}

TEST(DemoLabeller, AnEnvWithoutKnownNamesAsksForThem) {
  try {
    (void)robosuite_scene("NutAssembly");
    ADD_FAILURE() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("give them with --object and --container"), std::string::npos);
  }
}

}  // namespace
}  // namespace densereward
