// EpisodeStart: an episode that begins from a given state instead of a scene drawn from its seed.
// An imported demonstration's frame k (core/demos/demo_branch.h) is one: its scene read from the
// demo's model, the arm where the demo had it, the tracker as it stood after that frame, and the
// demo's frames up to it, which become the first frames of the episode's record. The episode's
// failure mode then acts from there: the demo is branched into a simulated failure of its scene.
//
// What it restores, and what it cannot (docs/generating-data.md, "Branches"):
// - the bodies at their poses of frame k and the arm at its joints, at rest: the velocities of the
//   frame are not restored (the branch starts before the hand touches anything, where the object
//   is at rest and the arm is position-controlled), and the scene settles for episode.settle_time
//   with the arm held there before the first step counts;
// - the label goes on from the tracker of frame k, so the progress carries over the branch frame;
//   the time of the first simulated frame follows frame k's by the frame interval.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/episode/episode_tracker.h"
#include "core/scene/scene_sampler.h"
#include "densereward/episode.h"
#include "densereward/world.h"

namespace densereward {

struct EpisodeStart {
  WorldSpec world;      // the robot (its home: where the demo began) and the bodies at frame k
  SceneInstance scene;  // target, container, table height, cameras, instruction
  VecX arm;             // the arm's joints at frame k
  double opening = 0;   // the gripper's opening at frame k (m)
  std::optional<EpisodeTracker> tracker;  // after frame k; empty: started afresh, as a drawn scene's
  double time = 0;      // the time of frame k (s)

  // The record before the branch: frames 0..k (the last one's action is the branch's first
  // command), the events among them, every frame's link and body poses (the renderer draws them
  // with the rest), and where the object was at frame 0 (the checks measure displacement from it).
  std::vector<FrameRecord> frames;
  EventLog events;
  std::vector<std::vector<Pose>> links, bodies;
  Pose object_initial_pose = Pose::Identity();
  Vec3 container_centre = Vec3::Zero();  // the task's region in the container's frame (EpisodeRecord's)
  std::string source;     // the record's source ("robosuite")
  std::string branch_of;  // what was branched ("demo_3 of lift.hdf5"), stored with the episode
};

}  // namespace densereward
