// The reward-model contract of a VLM: what a model fine-tuned on `densereward export swift` data
// was shown, so that whatever queries it later (the `openai_vlm` scorer, behind `eval`, `mpc` or
// the reward service) shows it the same: the system prompt, the user turn's layout, how each
// image is encoded, the camera and frame size, and the history (count and stride in seconds,
// picked by densereward/history.h).
//
// The user turn is the history frames, oldest first, then the current frame, then the text
// user_text(instruction). `export swift` writes the contract as <name>.contract.json beside its
// JSONL; the `openai_vlm` scorer given that file (`contract: ...`) sends exactly this and refuses
// to start when its own settings say otherwise. Reading and writing the file needs
// nlohmann/json (header-only, Debian's nlohmann-json3-dev).
#pragma once

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "densereward/history.h"

namespace densereward {

struct VlmContract {
  static constexpr const char* kFormat = "densereward.vlm_reward_contract/1";

  std::string system_prompt;   // the prompt file's text, trailing blanks and newlines removed
  int history = 2;             // history frames before the current one
  double history_stride = kDefaultHistoryStride;  // seconds between them
  std::string camera = "exterior";
  std::string image_encoding = "jpeg";  // "jpeg" (OpenCV's encoder at jpeg_quality) or "png"
  int jpeg_quality = 92;
  int image_width = 0, image_height = 0;  // frames are sent at this size; 0: as recorded

  // The text after the images: the task and the question.
  [[nodiscard]] static std::string user_text(std::string instruction) {
    while (!instruction.empty() && (instruction.back() == '.' || instruction.back() == ' ')) instruction.pop_back();
    return "Task: " + instruction + ". Output the reward of the last frame.";
  }
  [[nodiscard]] int images_per_turn() const { return history + 1; }

  // The prompt as the contract keeps it.
  [[nodiscard]] static std::string trim_prompt(std::string text) {
    while (!text.empty() && (text.back() == '\n' || text.back() == ' ' || text.back() == '\r' || text.back() == '\t'))
      text.pop_back();
    return text;
  }

  [[nodiscard]] nlohmann::json to_json() const {
    return {{"format", kFormat},
            {"system_prompt", system_prompt},
            {"user_turn", "history images oldest first, the current image, then the text"},
            {"user_text", user_text("{instruction}")},
            {"history", history},
            {"history_stride_s", history_stride},
            {"camera", camera},
            {"image_encoding", image_encoding},
            {"jpeg_quality", jpeg_quality},
            {"image_size", {image_width, image_height}},
            {"answer", "the reward of the current frame, a number in [0, 1] with three decimals"}};
  }

  // Throws std::runtime_error naming `where` and the key.
  [[nodiscard]] static VlmContract from_json(const nlohmann::json& j, const std::string& where) {
    VlmContract c;
    try {
      if (j.at("format").get<std::string>() != kFormat)
        throw std::runtime_error("format '" + j.at("format").get<std::string>() + "' is not " + kFormat);
      if (j.at("user_text").get<std::string>() != user_text("{instruction}"))
        throw std::runtime_error("user_text '" + j.at("user_text").get<std::string>() +
                                 "' is another turn layout than this build's '" + user_text("{instruction}") + "'");
      c.system_prompt = j.at("system_prompt").get<std::string>();
      c.history = j.at("history").get<int>();
      c.history_stride = j.at("history_stride_s").get<double>();
      c.camera = j.at("camera").get<std::string>();
      c.image_encoding = j.at("image_encoding").get<std::string>();
      c.jpeg_quality = j.at("jpeg_quality").get<int>();
      c.image_width = j.at("image_size").at(0).get<int>();
      c.image_height = j.at("image_size").at(1).get<int>();
    } catch (const nlohmann::json::exception& e) {
      throw std::runtime_error(where + ": not a reward-model contract (" + e.what() + ")");
    } catch (const std::runtime_error& e) {
      throw std::runtime_error(where + ": " + e.what());
    }
    if (c.image_encoding != "jpeg" && c.image_encoding != "png")
      throw std::runtime_error(where + ": image_encoding '" + c.image_encoding + "' is neither jpeg nor png");
    if (c.history < 0 || !(c.history_stride > 0) || c.jpeg_quality < 1 || c.jpeg_quality > 100 || c.image_width < 0 ||
        c.image_height < 0)
      throw std::runtime_error(where + ": history, history_stride_s, jpeg_quality or image_size is out of range");
    return c;
  }

  [[nodiscard]] static VlmContract load(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error("reward-model contract '" + path + "' cannot be read");
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(in);
    } catch (const nlohmann::json::exception& e) {
      throw std::runtime_error(path + ": not JSON (" + e.what() + ")");
    }
    return from_json(j, path);
  }

  // What differs between two contracts, one phrase per difference ("history 3 (contract: 2)");
  // empty when they agree.
  [[nodiscard]] std::vector<std::string> differences(const VlmContract& contract) const {
    std::vector<std::string> out;
    auto num = [](double v) {
      std::ostringstream s;
      s << v;
      return s.str();
    };
    if (system_prompt != contract.system_prompt) out.push_back("another system prompt");
    if (history != contract.history)
      out.push_back("history " + std::to_string(history) + " (contract: " + std::to_string(contract.history) + ")");
    if (std::abs(history_stride - contract.history_stride) > 1e-9)
      out.push_back("history_stride " + num(history_stride) + " s (contract: " + num(contract.history_stride) + " s)");
    if (image_encoding != contract.image_encoding)
      out.push_back("image encoding " + image_encoding + " (contract: " + contract.image_encoding + ")");
    if (image_encoding == "jpeg" && contract.image_encoding == "jpeg" && jpeg_quality != contract.jpeg_quality)
      out.push_back("jpeg quality " + std::to_string(jpeg_quality) + " (contract: " + std::to_string(contract.jpeg_quality) + ")");
    return out;
  }
};

}  // namespace densereward
