// Plain value types shared by every plugin interface: poses, images, joint vectors.
//
// Geometry uses Eigen (double precision, metres, radians, right-handed, z up, world frame unless a
// name says otherwise). Images are tightly described views over bytes owned by the caller, so a
// plugin can read frames without copying and without linking an image library.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

namespace densereward {

using Vec3 = Eigen::Vector3d;
using Quat = Eigen::Quaterniond;
using Pose = Eigen::Isometry3d;  // rigid transform: rotation + translation
using VecX = Eigen::VectorXd;

// A read-only view of an 8-bit image, row-major, channels interleaved (RGB for colour).
struct ImageView {
  const std::uint8_t* data = nullptr;
  int width = 0;
  int height = 0;
  int channels = 3;
  std::size_t row_stride = 0;  // bytes per row; 0 means width * channels
  [[nodiscard]] std::size_t stride() const {
    return row_stride ? row_stride : static_cast<std::size_t>(width) * channels;
  }
  [[nodiscard]] bool empty() const { return data == nullptr || width <= 0 || height <= 0; }
};

// An owned 8-bit image (RGB unless channels says otherwise).
struct Image {
  int width = 0;
  int height = 0;
  int channels = 3;
  std::vector<std::uint8_t> pixels;
  [[nodiscard]] ImageView view() const {
    return {pixels.data(), width, height, channels, static_cast<std::size_t>(width) * channels};
  }
};

// A metric depth image (metres along the optical axis), float per pixel, row-major.
struct DepthImage {
  int width = 0;
  int height = 0;
  std::vector<float> metres;
};

// Pinhole intrinsics in pixels; image origin top-left, x right, y down.
struct CameraIntrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  int width = 0, height = 0;
};

}  // namespace densereward
