// openai_vlm: a reward model behind any OpenAI-compatible chat-completions server (vLLM, SGLang,
// llama.cpp server). Each frame is sent as the paper's system prompt, the history frames and the
// current frame as base64 PNG image parts, and the instruction; the answer must be a bare number in
// [0, 1] ("0.374", surrounding whitespace allowed) — anything else is an error for that frame,
// counted by the evaluation, never a zero. Timeouts, retries with backoff on network errors, 429
// and 5xx, and a limit on concurrent requests for batches.
// Eigen (through the SDK) must come before httplib: httplib pulls in <resolv.h>, whose `_res`
// macro would rename a parameter inside Eigen's templates.
#include "densereward/plugin.h"
#include "densereward/scorer.h"

#include <httplib.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <future>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <regex>
#include <sstream>
#include <thread>

namespace {

using namespace densereward;
using nlohmann::json;

std::string base64(const std::vector<unsigned char>& data) {
  static const char* a = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((data.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < data.size(); i += 3) {
    const unsigned v = (data[i] << 16) | (data[i + 1] << 8) | data[i + 2];
    out += a[(v >> 18) & 63];
    out += a[(v >> 12) & 63];
    out += a[(v >> 6) & 63];
    out += a[v & 63];
  }
  if (i + 1 == data.size()) {
    const unsigned v = data[i] << 16;
    out += a[(v >> 18) & 63];
    out += a[(v >> 12) & 63];
    out += "==";
  } else if (i + 2 == data.size()) {
    const unsigned v = (data[i] << 16) | (data[i + 1] << 8);
    out += a[(v >> 18) & 63];
    out += a[(v >> 12) & 63];
    out += a[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

std::string png_data_url(const ImageView& im) {
  cv::Mat rgb(im.height, im.width, CV_8UC3, const_cast<std::uint8_t*>(im.data), im.stride());
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  std::vector<unsigned char> png;
  cv::imencode(".png", bgr, png);
  return "data:image/png;base64," + base64(png);
}

class OpenAiVlmScorer final : public Scorer {
 public:
  using Interface = Scorer;
  static constexpr const char* kName = "openai_vlm";
  static constexpr const char* kDoc = "a VLM behind an OpenAI-compatible chat-completions server (vLLM, SGLang, llama.cpp)";
  static ParamList declare_params() {
    return {param_string("url", "", "server base URL (default: $DENSEREWARD_VLM_URL, else http://127.0.0.1:8000)"),
            param_string("model", "", "model name (default: $DENSEREWARD_VLM_MODEL, else 'densereward')"),
            param_string("api_key_env", "OPENAI_API_KEY", "environment variable holding the API key (may be unset)"),
            param_string("prompt_file", "prompts/reward_prompt.txt", "system prompt, relative to the config file"),
            param_int("history", 2, 0, 3, "history frames sent before the current one"),
            param_double("history_stride", 0.2, 0.001, 60.0, "seconds between history frames"),
            param_double("timeout", 30.0, 0.1, 3600.0, "seconds to wait for one answer"),
            param_int("retries", 2, 0, 20, "retries after a network error, 429 or 5xx"),
            param_int("concurrency", 4, 1, 256, "requests in flight for a batch"),
            param_int("max_tokens", 8, 1, 4096, "answer length limit")};
  }

  explicit OpenAiVlmScorer(const Params& p)
      : history_(static_cast<int>(p.get_int("history"))), stride_(p.get_double("history_stride")),
        timeout_(p.get_double("timeout")), retries_(static_cast<int>(p.get_int("retries"))),
        concurrency_(static_cast<int>(p.get_int("concurrency"))), max_tokens_(static_cast<int>(p.get_int("max_tokens"))) {
    url_ = p.get_string("url");
    if (url_.empty()) url_ = env("DENSEREWARD_VLM_URL", "http://127.0.0.1:8000");
    while (!url_.empty() && url_.back() == '/') url_.pop_back();
    model_ = p.get_string("model");
    if (model_.empty()) model_ = env("DENSEREWARD_VLM_MODEL", "densereward");
    key_ = env(p.get_string("api_key_env").c_str(), "");
    // Relative to the config file; a config made on the command line is looked up from the
    // working directory and its configs/ folder.
    const std::string given = p.get_string("prompt_file");
    std::vector<std::string> tried;
    if (!given.empty() && given[0] == '/') tried = {given};
    else tried = {p.base_dir + "/" + given, p.base_dir + "/configs/" + given};
    std::ifstream in;
    for (const std::string& path : tried) {
      in.open(path);
      if (in) break;
      in.clear();
    }
    if (!in.is_open()) throw std::invalid_argument("prompt_file '" + given + "' cannot be read (tried " + tried[0] +
                                                   (tried.size() > 1 ? " and " + tried[1] : std::string()) + ")");
    std::stringstream ss;
    ss << in.rdbuf();
    prompt_ = ss.str();
    const auto pos = url_.find("://");
    if (url_.rfind("http://", 0) != 0 || pos == std::string::npos)
      throw std::invalid_argument("url '" + url_ + "' must start with http://");
  }

  int history_length() const override { return history_; }
  double history_stride() const override { return stride_; }

  Result<double> score(const ScoreInput& in) override {
    try {
      return ask(in);
    } catch (const std::exception& e) {
      return Status::error(std::string("openai_vlm: ") + e.what());
    }
  }

  std::vector<Result<double>> score_batch(std::span<const ScoreInput> inputs) override {
    std::vector<Result<double>> out(inputs.size(), Status::error("not scored"));
    for (size_t start = 0; start < inputs.size(); start += static_cast<size_t>(concurrency_)) {
      const size_t end = std::min(inputs.size(), start + static_cast<size_t>(concurrency_));
      std::vector<std::future<Result<double>>> running;
      for (size_t i = start; i < end; ++i)
        running.push_back(std::async(std::launch::async, [this, &inputs, i] { return score(inputs[i]); }));
      for (size_t i = start; i < end; ++i) out[i] = running[i - start].get();
    }
    return out;
  }

 private:
  static std::string env(const char* name, const std::string& fallback) {
    const char* v = std::getenv(name);
    return v && *v ? std::string(v) : fallback;
  }

  Result<double> ask(const ScoreInput& in) const {
    json content = json::array();
    for (const ImageView& h : in.history) content.push_back({{"type", "image_url"}, {"image_url", {{"url", png_data_url(h)}}}});
    content.push_back({{"type", "image_url"}, {"image_url", {{"url", png_data_url(in.current)}}}});
    content.push_back({{"type", "text"}, {"text", "Task: " + in.instruction}});
    const json body = {{"model", model_},
                       {"messages", json::array({{{"role", "system"}, {"content", prompt_}}, {{"role", "user"}, {"content", content}}})},
                       {"temperature", 0},
                       {"max_tokens", max_tokens_}};
    const std::string text = body.dump();
    httplib::Client client(url_);
    const auto secs = static_cast<time_t>(timeout_);
    const auto usecs = static_cast<time_t>((timeout_ - static_cast<double>(secs)) * 1e6);
    client.set_connection_timeout(secs, usecs);
    client.set_read_timeout(secs, usecs);
    client.set_write_timeout(secs, usecs);
    httplib::Headers headers;
    if (!key_.empty()) headers.emplace("Authorization", "Bearer " + key_);
    std::string last;
    for (int attempt = 0; attempt <= retries_; ++attempt) {
      if (attempt > 0) std::this_thread::sleep_for(std::chrono::milliseconds(100 << std::min(attempt, 6)));
      auto res = client.Post("/v1/chat/completions", headers, text, "application/json");
      if (!res) {
        last = "no answer from " + url_ + " (" + httplib::to_string(res.error()) + ")";
        continue;
      }
      if (res->status == 429 || res->status >= 500) {
        last = "server answered HTTP " + std::to_string(res->status);
        continue;
      }
      if (res->status != 200) return Status::error("server answered HTTP " + std::to_string(res->status) + ": " + res->body.substr(0, 200));
      json answer;
      try {
        answer = json::parse(res->body);
      } catch (const json::parse_error&) {
        return Status::error("the server's answer is not JSON");
      }
      if (!answer.contains("choices") || answer["choices"].empty() || !answer["choices"][0].contains("message") ||
          !answer["choices"][0]["message"].contains("content") || !answer["choices"][0]["message"]["content"].is_string())
        return Status::error("the server's answer has no choices[0].message.content");
      return parse_reward(answer["choices"][0]["message"]["content"].get<std::string>());
    }
    return Status::error(last + " after " + std::to_string(retries_ + 1) + " attempts");
  }

  static Result<double> parse_reward(const std::string& s) {
    static const std::regex number(R"(^\s*(1(\.0*)?|0?\.\d+|0)\s*$)");
    std::smatch m;
    if (!std::regex_match(s, m, number))
      return Status::error("answer '" + s.substr(0, 40) + "' is not a number in [0, 1]");
    return std::stod(m[1].str());
  }

  int history_;
  double stride_;
  double timeout_;
  int retries_, concurrency_, max_tokens_;
  std::string url_, model_, key_, prompt_;
};

}  // namespace

DENSEREWARD_PLUGIN("openai_vlm", "0.1.0", OpenAiVlmScorer)
