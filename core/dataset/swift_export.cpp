#include "core/dataset/swift_export.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <sstream>

#include "core/common/errors.h"
#include "core/common/json.h"

namespace fs = std::filesystem;

namespace densereward {

long export_swift(const DatasetReader& data, const SwiftOptions& o, const std::string& jsonl) {
  if (o.history < 0 || o.history > 3) throw ConfigError("--history must be 0..3, not " + std::to_string(o.history));
  if (!(o.stride > 0)) throw ConfigError("--history-stride must be above 0 seconds");
  if (o.every < 1) throw ConfigError("--every must be at least 1");
  std::ifstream pin(o.prompt_file);
  if (!pin) throw ConfigError("prompt file '" + o.prompt_file + "' cannot be read (--prompt)");
  std::stringstream ps;
  ps << pin.rdbuf();
  std::string prompt = ps.str();
  while (!prompt.empty() && (prompt.back() == '\n' || prompt.back() == ' ')) prompt.pop_back();

  const fs::path out = fs::absolute(jsonl);
  const fs::path image_dir = out.parent_path() / (out.stem().string() + "_images");
  std::error_code ec;
  fs::create_directories(image_dir, ec);
  if (ec) throw RunError("cannot create '" + image_dir.string() + "': " + ec.message());
  const fs::path tmp = out.string() + ".tmp";
  std::ofstream f(tmp);
  if (!f) throw RunError("cannot write '" + out.string() + "'");
  long samples = 0;
  for (const EpisodeSummary& e : data.episodes()) {
    if (std::find(e.cameras.begin(), e.cameras.end(), o.camera) == e.cameras.end())
      throw ConfigError("episode " + e.group + " has no camera '" + o.camera + "' (--camera)");
    const std::vector<Image> frames = data.images(e, o.camera);
    const fs::path dir = image_dir / e.group;
    fs::create_directories(dir, ec);
    std::set<size_t> written;
    auto frame_path = [&](size_t t) {
      char name[64];
      std::snprintf(name, sizeof(name), "%s_%06zu.jpg", o.camera.c_str(), t);
      const fs::path p = dir / name;
      if (!written.count(t)) {
        const Image& im = frames[t];
        cv::Mat rgb(im.height, im.width, CV_8UC3, const_cast<std::uint8_t*>(im.pixels.data()));
        cv::Mat bgr;
        cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
        if (!cv::imwrite(p.string(), bgr, {cv::IMWRITE_JPEG_QUALITY, 92}))
          throw RunError("cannot write '" + p.string() + "' (is the disk full?)");
        written.insert(t);
      }
      return p.string();
    };
    const std::vector<double> times = frame_times(frames.size(), e.frame_dt);
    for (size_t t = 0; t < frames.size(); t += static_cast<size_t>(o.every)) {
      std::vector<std::string> images;
      for (size_t i : history_frames(times, t, o.history, o.stride)) images.push_back(frame_path(i));
      images.push_back(frame_path(t));
      std::string user;
      for (size_t i = 0; i < images.size(); ++i) user += "<image>";
      user += "Task: " + e.instruction + ". Output the reward of the last frame.";
      char answer[16];
      std::snprintf(answer, sizeof(answer), "%.3f", static_cast<double>(e.rewards[t]));
      Json sample;
      sample["messages"] = Json::array({Json{{"role", "system"}, {"content", prompt}},
                                        Json{{"role", "user"}, {"content", user}},
                                        Json{{"role", "assistant"}, {"content", answer}}});
      sample["images"] = images;
      f << json_text(sample) << "\n";
      ++samples;
    }
  }
  f.close();
  if (!f) throw RunError("cannot write '" + out.string() + "' (is the disk full?)");
  fs::rename(tmp, out, ec);
  if (ec) throw RunError("cannot write '" + out.string() + "': " + ec.message());
  return samples;
}

}  // namespace densereward
