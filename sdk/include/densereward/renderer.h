// Renderer: RGB and metric depth images of a world in any engine's state.
//
// Contract for a plugin author:
//  - build() receives the same WorldSpec the physics backend got, and the cameras. The renderer
//    draws from this backend-independent geometry, posed with PhysicsBackend::poses(), so images
//    are comparable across simulators (the same pixels for the same poses, whatever the engine).
//  - render() fills the RGB image (and the depth image when asked and non-null) of one camera.
//    Depth is metric (metres along the optical axis). Images are row-major, top row first.
//  - intrinsics() and camera_pose() describe the pinhole camera of the last render() of that
//    camera (mounted cameras move with their link): x right, y down, z forward.
//  - Deterministic: the same poses give the same bytes. One instance serves one thread, which must
//    be the thread that called build() (GL contexts are bound to a thread).
//  - A missing display or GL driver is an error value with the reason, never a crash.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "densereward/status.h"
#include "densereward/types.h"
#include "densereward/world.h"

namespace densereward {

struct CameraSpec {
  std::string name;
  int width = 224, height = 224;
  double fovy_deg = 45.0;  // vertical field of view
  // "world" or the name of a robot link the camera is fixed to (a wrist camera: the hand link).
  std::string mount = "world";
  Vec3 position{1.0, 0.0, 0.6};  // in the mount frame
  Vec3 target{0.4, 0.0, 0.0};    // a point the camera looks at, in the mount frame
  Vec3 up{0.0, 0.0, 1.0};        // image up, in the mount frame
};

class Renderer {
 public:
  static constexpr const char* kKind = "renderer";
  static constexpr std::uint32_t kInterfaceVersion = 1;

  Renderer() = default;
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;
  virtual ~Renderer() = default;

  virtual Status build(const WorldSpec& world, const std::vector<CameraSpec>& cameras) = 0;
  // Poses as given by PhysicsBackend::poses().
  virtual Status render(const std::vector<Pose>& link_poses, const std::vector<Pose>& body_poses,
                        int camera, Image& rgb, DepthImage* depth) = 0;
  [[nodiscard]] virtual CameraIntrinsics intrinsics(int camera) const = 0;
  [[nodiscard]] virtual Pose camera_pose(int camera) const = 0;
};

}  // namespace densereward
