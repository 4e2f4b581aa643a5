// What one episode attempt produces: its labelled record, camera frames, scene and the time
// spent in each stage. A light header: the dataset writers and the generator read these types
// without depending on how an episode is run.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "core/scene/scene_sampler.h"
#include "densereward/episode.h"
#include "densereward/renderer.h"

namespace densereward {

// The rejection keys (followed by the engine's message) of an attempt whose world the physics engine
// or the renderer could not build at all. The same one on kSameBuildErrorSeeds seeds in a row stops
// the run: no seed changes a world the engine refuses (a name it reserves, a mesh it cannot compile).
inline constexpr const char* kPhysicsBuildFailed = "physics build failed: ";
inline constexpr const char* kRendererBuildFailed = "renderer build failed: ";
inline constexpr int kSameBuildErrorSeeds = 3;

struct StageTimes {
  double scene = 0, grasp = 0, ik = 0, planning = 0, physics = 0, rendering = 0, labelling = 0;
  int plans = 0;
  std::vector<double> plan_seconds;  // one per planning request
  long steps = 0;    // physics steps (of the engine's timestep)
  long renders = 0;  // camera images rendered (dataset frames and grasp views)
};

struct EpisodeResult {
  bool accepted = false;
  std::string reject_reason;  // a stable key: "no grasp", "no plan", "object not lifted", ...
  std::string reject_detail;  // the numbers behind it, when there are any ("0.012 m deep at t = 3.1 s")
  EpisodeRecord record;
  // The frames the failure mode named for its reward curve (CurveRequest::anchors): "failure" is
  // where the episode went wrong by its mode's own account, the fault the report marks. Stored
  // as the "curve_anchors" attribute.
  std::map<std::string, int> curve_anchors;
  // The container's extents in its own frame (its pose is record.container_pose), and the values
  // the failure mode put in EpisodeContext::notes: stored as the "container_size" and "notes" attributes.
  Vec3 container_size = Vec3::Zero();
  std::map<std::string, double> notes;
  std::vector<std::string> camera_names;
  std::vector<std::vector<Image>> images;  // [camera][frame]
  // What each camera was when its frames were drawn: its intrinsics and, per frame, its pose in
  // the world (x right, y down, z forward), a mounted camera moving with its link.
  std::vector<CameraIntrinsics> camera_intrinsics;   // [camera]
  std::vector<std::vector<Pose>> camera_poses;        // [camera][frame]
  SceneInstance scene;
  StageTimes times;
  // An episode begun from a given state (episode_start.h): what it branched and the last frame it
  // kept (frames 0..branch_frame are the branched record's); -1 for an episode of its own.
  std::string branch_of;
  int branch_frame = -1;
  // A demonstration recorded by others: its own actions as recorded, one row per frame (robosuite's
  // controller input), and what they mean (the recording's env_info); empty for any other episode.
  Eigen::MatrixXd source_actions;
  std::string source_actions_info;
};

}  // namespace densereward
