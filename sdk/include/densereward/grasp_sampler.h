// GraspSampler: ranked parallel-jaw grasp candidates from RGB-D views of the scene.
//
// Contract for a plugin author:
//  - Input: two or more calibrated RGB-D views (metric depth, intrinsics, camera pose in the
//    world) and a per-pixel mask of the target object where the core can provide it; the gripper's
//    maximum opening and finger depth.
//  - Output: at most `max_candidates` grasps, best first. A grasp pose is the TCP frame in the
//    world: its z axis is the approach direction (pointing into the object), its y axis the
//    closing direction of the fingers; `width` is the opening needed.
//  - No candidate is not an error: return an empty list and the episode is rejected with reason
//    "no grasp". Errors are for broken inputs.
//  - Random draws come only from `seed`.
#pragma once

#include <cstdint>
#include <vector>

#include "densereward/status.h"
#include "densereward/types.h"

namespace densereward {

struct RgbdView {
  ImageView rgb;
  const float* depth = nullptr;  // metres, width*height, 0 where nothing was hit
  const std::uint8_t* target_mask = nullptr;  // width*height, nonzero on the target; may be null
  CameraIntrinsics intrinsics;
  Pose camera_pose = Pose::Identity();  // camera frame in the world: x right, y down, z forward
};

struct GripperGeometry {
  double max_opening = 0.08;   // metres
  double finger_depth = 0.04;  // length of the finger pads along the approach direction
  double finger_width = 0.02;
};

struct GraspCandidate {
  Pose pose = Pose::Identity();
  double width = 0.0;
  double score = 0.0;  // higher is better
};

struct GraspRequest {
  std::vector<RgbdView> views;
  GripperGeometry gripper;
  Vec3 table_normal = Vec3::UnitZ();
  double table_height = 0.0;
  std::uint64_t seed = 0;
};

class GraspSampler {
 public:
  static constexpr const char* kKind = "grasp";
  static constexpr std::uint32_t kInterfaceVersion = 1;

  GraspSampler() = default;
  GraspSampler(const GraspSampler&) = delete;
  GraspSampler& operator=(const GraspSampler&) = delete;
  virtual ~GraspSampler() = default;

  // Candidates, best first. When the object offers none, return an error whose message starts with
  // kNoGrasp and says why ("no grasp: the widest ... exceeds the opening"): the episode is
  // rejected as "no grasp" with the rest as its detail, so the statistics keep one row for the
  // cause and show the reason beside it. Any other error is a sampler failure.
  virtual Result<std::vector<GraspCandidate>> sample(const GraspRequest& request) = 0;
  static constexpr const char* kNoGrasp = "no grasp: ";
};

}  // namespace densereward
