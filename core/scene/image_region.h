// Where a camera's image shows a point or a body, in the pinhole model a renderer describes its
// last render of a camera with (Renderer::intrinsics and camera_pose: x right, y down, z forward).
// The episode runner checks with it that the object is in view; MPC's recordings keep where each
// candidate's frames show the object and the container, so that an explanation of a scorer can say
// which of them its score rests on (core/evaluation/occlusion.h).
#pragma once

#include <optional>

#include "densereward/types.h"
#include "densereward/world.h"

namespace densereward {

// The pixel (x right, y down) `world_point` projects to; nullopt when it is not in front of the
// camera.
std::optional<Eigen::Vector2d> project_point(const CameraIntrinsics& k, const Pose& camera, const Vec3& world_point);

// A body in an image: the projection of the centre of the world-aligned box around its geometry, and
// the radius, at that centre's depth, of the sphere around that box (so the disc holds the body
// wherever it turns, a little generously). nullopt when the centre is not in front of the camera or
// the body has no geometry.
struct ImageDisc {
  double x = 0, y = 0, radius = 0;
};
std::optional<ImageDisc> body_in_image(const CameraIntrinsics& k, const Pose& camera, const BodySpec& body,
                                       const Pose& pose);

}  // namespace densereward
