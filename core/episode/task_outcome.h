// What an episode achieved of the task, by the label's own tests (densereward/label.h): the
// outcome shares `mpc` reports per row, so that a distance is never the only measure of steering.
#pragma once

#include "core/episode/episode_tracker.h"

namespace densereward {

struct TaskOutcome {
  static constexpr double kLift = 0.05;  // m above where the object rested: a lift

  bool contact = false;  // a finger touched the object
  bool grasp = false;    // the gripper closed on it with two fingers (the tracker's grip)
  bool lift = false;     // held (a grip carrying it off the table) at least kLift above its rest
  bool placed = false;   // let go inside the container

  // Takes one control step's sample, after the tracker took it; `rest_z` is the object's height at rest.
  void update(const EpisodeTracker& tracker, const StateSample& s, double rest_z) {
    contact = contact || s.finger_contacts > 0;
    grasp = grasp || tracker.gripping();
    lift = lift || (tracker.holding() && s.object_position.z() - rest_z >= kLift);
    placed = placed || (tracker.released() && tracker.in_container(s));
  }
};

}  // namespace densereward
