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
#include "core/common/files.h"
#include "core/common/json.h"

namespace fs = std::filesystem;

namespace densereward {

std::string contract_path_of(const std::string& jsonl) {
  const fs::path p(jsonl);
  return (p.parent_path() / (p.stem().string() + ".contract.json")).string();
}

namespace {

// The export itself, into `tmp` and `image_dir`; export_swift removes both when it throws.
SwiftExport export_swift_into(const DatasetReader& data, const SwiftOptions& o, VlmContract& contract,
                              const std::set<int>& wanted, const fs::path& out, const fs::path& image_dir,
                              const fs::path& tmp) {
  std::error_code ec;
  std::ofstream f(tmp);
  if (!f) throw RunError("cannot write '" + out.string() + "'");
  SwiftExport result;
  result.skipped = data.damaged();
  for (const EpisodeSummary& e : data.episodes()) {
    if (!wanted.count(e.index)) continue;
    if (std::find(e.cameras.begin(), e.cameras.end(), o.camera) == e.cameras.end())
      throw ConfigError("episode " + e.group + " has no camera '" + o.camera + "' (--camera)");
    std::vector<Image> frames;
    try {
      frames = data.images(e, o.camera);
    } catch (const DamagedEpisodeError& d) {
      if (!data.skips_damaged()) throw;
      result.skipped.push_back(d.damage);
      continue;
    }
    ++result.episodes;
    if (!frames.empty() && contract.image_width == 0) {
      contract.image_width = frames[0].width;
      contract.image_height = frames[0].height;
    }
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
        // Encoded as the openai_vlm scorer encodes what it sends (cv::imencode at the contract's
        // quality), so the fine-tuned model is queried with the same bytes it was trained on.
        std::vector<unsigned char> jpeg;
        cv::imencode(".jpg", bgr, jpeg, {cv::IMWRITE_JPEG_QUALITY, contract.jpeg_quality});
        std::ofstream img(p, std::ios::binary);
        img.write(reinterpret_cast<const char*>(jpeg.data()), static_cast<std::streamsize>(jpeg.size()));
        if (!img) throw RunError("cannot write '" + p.string() + "' (is the disk full?)");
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
      user += VlmContract::user_text(e.instruction);
      char answer[16];
      std::snprintf(answer, sizeof(answer), "%.3f", static_cast<double>(e.rewards[t]));
      Json sample;
      sample["messages"] = Json::array({Json{{"role", "system"}, {"content", contract.system_prompt}},
                                        Json{{"role", "user"}, {"content", user}},
                                        Json{{"role", "assistant"}, {"content", answer}}});
      sample["images"] = images;
      f << json_text(sample) << "\n";
      ++result.samples;
    }
  }
  f.close();
  if (!f) throw RunError("cannot write '" + out.string() + "' (is the disk full?)");
  // The contract first: a JSONL that can be seen has the contract it was made with beside it.
  result.contract_path = contract_path_of(out.string());
  write_file_atomic(result.contract_path, contract.to_json().dump(2) + "\n");
  fs::rename(tmp, out, ec);
  if (ec) throw RunError("cannot write '" + out.string() + "': " + ec.message());
  return result;
}

}  // namespace

SwiftExport export_swift(const DatasetReader& data, const SwiftOptions& o, const std::string& jsonl) {
  if (o.history < 0 || o.history > 3) throw ConfigError("--history must be 0..3, not " + std::to_string(o.history));
  if (!(o.stride > 0)) throw ConfigError("--history-stride must be above 0 seconds");
  if (o.every < 1) throw ConfigError("--every must be at least 1");
  std::ifstream pin(o.prompt_file);
  if (!pin) throw ConfigError("prompt file '" + o.prompt_file + "' cannot be read (--prompt)");
  std::stringstream ps;
  ps << pin.rdbuf();
  VlmContract contract;
  contract.system_prompt = VlmContract::trim_prompt(ps.str());
  contract.history = o.history;
  contract.history_stride = o.stride;
  contract.camera = o.camera;
  const std::vector<int> chosen = split_indices(data, o.split);
  if (chosen.empty()) throw ConfigError("the " + o.split.side + " side of '" + data.dir() + "' holds no episode");
  const std::set<int> wanted(chosen.begin(), chosen.end());

  const fs::path out = fs::absolute(jsonl);
  const fs::path image_dir = out.parent_path() / (out.stem().string() + "_images");
  std::error_code ec;
  const bool had_image_dir = fs::exists(image_dir, ec);
  fs::create_directories(image_dir, ec);
  if (ec) throw RunError("cannot create '" + image_dir.string() + "': " + ec.message());
  const fs::path tmp = out.string() + ".tmp";
  try {
    return export_swift_into(data, o, contract, wanted, out, image_dir, tmp);
  } catch (...) {
    fs::remove(tmp, ec);
    if (!had_image_dir) fs::remove_all(image_dir, ec);
    throw;
  }
}

}  // namespace densereward
