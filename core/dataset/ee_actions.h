// Actions in robomimic's convention, made from an episode's end-effector poses: per frame t the
// motion from frame t to frame t + 1 as a 7-D vector [dx dy dz, rx ry rz, gripper], the
// translation in the world frame divided by kPositionScale metres, the rotation R(t+1) R(t)^T as
// a world-frame axis-angle vector divided by kRotationScale radians, both clipped to [-1, 1], and
// the gripper -1 (open) or +1 (closed). This is robosuite's OSC_POSE controller with its default
// limits (output_max 0.05 m and 0.5 rad per step), the controller robomimic's, LIBERO's and
// MimicGen's policies were trained with, whose tanh-squashed outputs cannot fit the joint targets
// in metres the episode itself stores (`actions_joint`). The last frame has no motion.
#pragma once

#include <vector>

#include "densereward/episode.h"

namespace densereward {

inline constexpr double kPositionScale = 0.05;  // metres per unit of action
inline constexpr double kRotationScale = 0.5;   // radians per unit of action

struct EeActions {
  std::vector<float> values;  // frames x 7, row-major
  int clipped_frames = 0;     // frames with a component beyond +-1 before clipping
};

// `frames[t].action` ends with the commanded gripper opening in metres; the gripper is closed (+1)
// where that command is below half the widest command of the episode (every episode starts open).
EeActions ee_delta_actions(const std::vector<FrameRecord>& frames);

}  // namespace densereward
