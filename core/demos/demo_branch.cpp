#include "core/demos/demo_branch.h"

#include <algorithm>

#include "core/common/errors.h"
#include "core/kinematics/robot_kinematics.h"

namespace densereward {

BranchWindow branch_window(const LabelledDemo& demo, const std::string& what) {
  const EpisodeRecord& r = demo.episode.record;
  if (demo.episode.scene.container.empty())
    throw ConfigError(what + ": its task has no container, and a branch runs the product's pick-and-place, which ends "
                             "in one (name the container's body with --container)");
  if (r.frames.empty() || demo.links.size() != r.frames.size() || demo.trackers.size() != r.frames.size())
    throw ConfigError(what + ": it has no labelled frames to branch from");
  const double closed_below = 0.5 * RobotKinematics(demo.world.robot).max_opening();
  BranchWindow w;
  int touch = -1;
  for (size_t t = 0; t < r.frames.size(); ++t) {
    const FrameRecord& f = r.frames[t];
    if (w.close < 0 && f.action.size() > 0 && f.action[f.action.size() - 1] < closed_below) w.close = static_cast<int>(t);
    if (touch < 0 && (f.gripper_object_contact || f.robot_scene_contact)) touch = static_cast<int>(t);
  }
  // A collision (the hand or the arm on the object, a hard blow) is a touch too.
  for (const char* type : {events::kContact, events::kCollision})
    if (const auto e = r.events.first(type); e && (touch < 0 || e->frame < touch)) touch = e->frame;
  if (w.close < 0) throw ConfigError(what + ": its hand never closes, so it has no grasp to branch from");
  // The frame a closing command is sent from is the last one with the hand still open.
  w.last = w.close;
  if (touch >= 0) w.last = std::min(w.last, touch - 1);
  if (w.last < 0)
    throw ConfigError(what + ": it touches the object or the scene in its first frame, so no frame of it is untouched");
  return w;
}

int default_branch_frame(const BranchWindow& window) { return window.last / 2; }

EpisodeStart branch_start(const LabelledDemo& demo, int frame, const std::string& parent, double timestep,
                          const std::string& what) {
  const BranchWindow w = branch_window(demo, what);
  const EpisodeRecord& r = demo.episode.record;
  if (frame < 0 || frame > w.last)
    throw ConfigError(what + ": frame " + std::to_string(frame) + " cannot start a branch: a branch starts at frames 0.." +
                      std::to_string(w.last) + ", before the hand first touches anything or closes (frame " +
                      std::to_string(w.last + 1) + "), of " + std::to_string(r.frames.size()) + " frames");
  const auto k = static_cast<size_t>(frame);
  EpisodeStart s;
  s.world = demo.world;
  s.world.timestep = timestep;
  for (size_t b = 0; b < s.world.bodies.size(); ++b) s.world.bodies[b].pose = demo.bodies[k][b];
  s.scene = demo.episode.scene;
  s.scene.bodies = s.world.bodies;
  s.arm = r.frames[k].joint_positions;
  s.opening = r.frames[k].gripper_opening;
  s.tracker = demo.trackers[k];
  s.time = r.frames[k].time;
  s.frames.assign(r.frames.begin(), r.frames.begin() + frame + 1);
  for (const Event& e : r.events.all())
    if (e.frame <= frame) s.events.add(e);
  s.links.assign(demo.links.begin(), demo.links.begin() + frame + 1);
  s.bodies.assign(demo.bodies.begin(), demo.bodies.begin() + frame + 1);
  s.object_initial_pose = r.object_initial_pose;
  s.container_centre = r.container_centre;
  s.source = r.source;
  s.branch_of = parent;
  return s;
}

DemoGrasp::DemoGrasp(const LabelledDemo& demo, const BranchWindow& window, int frame) {
  const EpisodeRecord& r = demo.episode.record;
  const FrameRecord& closed = r.frames[static_cast<size_t>(window.close)];
  const Pose& object_then = r.frames[static_cast<size_t>(frame)].object_pose;
  grasp_.pose = object_then * closed.object_pose.inverse() * closed.ee_pose;
  grasp_.width = closed.gripper_opening;
  grasp_.score = 1.0;
}

Result<std::vector<GraspCandidate>> DemoGrasp::sample(const GraspRequest&) {
  return std::vector<GraspCandidate>{grasp_};
}

}  // namespace densereward
