// A demonstration recorded by others, labelled as the product labels its own episodes: every
// recorded state replayed (DemoReplay) into the product's robot model of the demo's robot, the
// contacts read by the same ContactProbe and every frame given to the same EpisodeTracker (events,
// phases, progress), the cameras rendered at the config's poses by the config's renderer. The result
// is an ordinary EpisodeResult, written like a generated one.
//
// What a robosuite demo does not say is taken so (docs/robots-scenes-cameras.md):
// - the gripper command is the action's last entry, robosuite's: >= 0 closes the hand (command 0),
//   < 0 opens it (the hand's widest opening); the hand opening on a lifted object is the release.
// - a task without a container (Lift) has none for the tracker: its label ends at Lift's share,
//   and it succeeds when the object was held TaskOutcome::kLift above its rest (a task with one:
//   when it was let go inside it). The task outcomes are the episode's notes.
// - the reward is the progress (the success mode's label), each frame one recorded state.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "core/demos/robosuite_demos.h"
#include "core/episode/episode_options.h"
#include "core/episode/episode_result.h"
#include "core/episode/episode_tracker.h"
#include "densereward/renderer.h"

namespace densereward {

// Where the task's parts are in the demo's model: robosuite's names unless given.
struct DemoScene {
  std::string robot_root = "robot0_base";
  std::string ee_link = "gripper0_right_eef";
  std::vector<std::string> finger_joints{"gripper0_right_finger_joint1", "gripper0_right_finger_joint2"};
  std::string object;     // the body with the object's free joint
  std::string container;  // empty: a task without one
  Vec3 container_centre = Vec3::Zero();  // where in the container's frame the object goes
  std::string table = "table";
  std::string instruction;
};
// robosuite's names for its environment `env` (Lift, PickPlaceCan, ...); ConfigError naming the
// env when it has none to offer (then give --object and --container).
DemoScene robosuite_scene(const std::string& env);

struct DemoLabelOptions {
  DemoScene scene;
  std::vector<std::string> asset_dirs;   // where the recording machine's assets are found again
  // The cameras for the demo's robot (a wrist camera is mounted on one of its links).
  std::function<std::vector<CameraSpec>(const RobotSpec&)> cameras;
  Renderer* renderer = nullptr;          // nullptr: no images
  EpisodeOptions episode;                // the tracker's d_place, lift_height, impact_force
  std::string source = "robosuite";
  std::string actions_info;              // what the demo's actions mean (the file's env_info), stored with them
};

struct LabelledDemo {
  EpisodeResult episode;
  std::vector<std::string> changes;  // what the model needed to compile in MuJoCo 2.2
  bool success = false;              // the tracker's verdict (see the header comment)
  // What a branch from one of its frames needs (core/demos/demo_branch.h): the demo's scene as every
  // engine gets it (its robot's home: the first state's arm joints), and per frame the poses the
  // renderer draws and the tracker after it.
  WorldSpec world;
  std::vector<std::vector<Pose>> links, bodies;
  std::vector<EpisodeTracker> trackers;
};

// Throws ConfigError naming the demo (its model, a name the model lacks, a state's width).
LabelledDemo label_demo(const RobosuiteDemo& demo, const std::string& file, const DemoLabelOptions& options);

}  // namespace densereward
