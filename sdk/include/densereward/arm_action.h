// ArmAction: one step of whatever drives the arm in the end-effector action space that MPC's
// candidates, the exploration source (a FailureMode with drives_arm()) and the RL environment share.
//
// What an action does is defined once, by the core's arm session (core/episode/arm_session.h), for
// every runner alike:
//  - a translation moves the TCP by `translation` (world frame, orientation kept): inverse
//    kinematics from the joints last commanded, then a joint-space line over `duration` seconds,
//    one joint target per control step; a target out of reach leaves the arm where it is;
//  - `toggle_gripper` opens the gripper when it is commanded closed and closes it when open, the
//    arm held where it is for `duration`. Opening a closed hand once the object has been lifted is
//    a release (the tracker's `release` or `release_away`), never a drop.
// candidate_actions() lists the 28 actions MPC scores at every decision (the paper's appendix C), in
// the order MPC numbers them; a mode that explores draws from the same list.
#pragma once

#include <vector>

#include "densereward/types.h"

namespace densereward {

struct ArmAction {
  Vec3 translation = Vec3::Zero();
  bool toggle_gripper = false;
  double duration = 0.4;  // seconds
};

// The size of candidate_actions(): 3^3 translations and the toggle.
inline constexpr int kCandidateActions = 28;

// The 27 translations of {-d, 0, +d}^3 (x varies fastest, then y, then z), then the gripper toggle;
// each runs `duration` seconds.
inline std::vector<ArmAction> candidate_actions(double d, double duration) {
  std::vector<ArmAction> out;
  out.reserve(kCandidateActions);
  for (int z = -1; z <= 1; ++z)
    for (int y = -1; y <= 1; ++y)
      for (int x = -1; x <= 1; ++x) out.push_back({Vec3(x * d, y * d, z * d), false, duration});
  out.push_back({Vec3::Zero(), true, duration});
  return out;
}

}  // namespace densereward
