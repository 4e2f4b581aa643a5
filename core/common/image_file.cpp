#include "core/common/image_file.h"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/common/errors.h"

namespace densereward {

void write_image(const std::string& path, const cv::Mat& image) {
  bool ok = false;
  try {
    ok = cv::imwrite(path, image);
  } catch (const cv::Exception& e) {
    throw RunError("cannot write '" + path + "': " + e.what());
  }
  if (!ok) throw RunError("cannot write '" + path + "' (is its directory there and writable?)");
}

}  // namespace densereward
