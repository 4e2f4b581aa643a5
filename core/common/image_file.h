// A picture written to a file with OpenCV (the format from the file's extension: PNG, JPEG, ...),
// shared by the previews, the evaluation plots, the occlusion maps and `scene render`.
#pragma once

#include <opencv2/core/mat.hpp>
#include <string>

namespace densereward {

// Writes `image` (8-bit BGR or grey, or 16-bit grey for PNG) to `path`. Throws RunError naming the
// file, with OpenCV's reason where it gives one, when it cannot be written.
void write_image(const std::string& path, const cv::Mat& image);

}  // namespace densereward
