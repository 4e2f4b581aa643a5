// openai_vlm: a reward model behind any OpenAI-compatible chat-completions server (vLLM, SGLang,
// llama.cpp server). Each frame is sent as the reward-model contract says (densereward/
// vlm_contract.h): the system prompt, the history frames and the current frame as base64 image
// parts (JPEG, as `export swift` writes the training images), then the task text; the answer must
// be a bare number in [0, 1] ("0.374", surrounding whitespace allowed) — anything else is an error
// for that frame, counted by the evaluation, never a zero. Given the contract file `export swift`
// wrote (`contract:`), the scorer sends exactly what the model was trained on and refuses settings
// that contradict it. Timeouts, retries with backoff on network errors, 429 and 5xx, and a limit
// on concurrent requests for batches. http:// and https:// (OpenSSL, certificates verified).
// Eigen (through the SDK) must come before httplib: httplib pulls in <resolv.h>, whose `_res`
// macro would rename a parameter inside Eigen's templates.
#include "densereward/plugin.h"
#include "densereward/scorer.h"
#include "densereward/vlm_contract.h"

#include <dlfcn.h>
#include <httplib.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <future>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <regex>
#include <sstream>
#include <thread>

#ifndef DENSEREWARD_CONFIG_DIR
#define DENSEREWARD_CONFIG_DIR "configs"
#endif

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

// A frame as the contract encodes it, as a data URL.
std::string image_data_url(const ImageView& im, const VlmContract& c) {
  cv::Mat rgb(im.height, im.width, CV_8UC3, const_cast<std::uint8_t*>(im.data), im.stride());
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  if (c.image_width > 0 && c.image_height > 0 && (bgr.cols != c.image_width || bgr.rows != c.image_height))
    cv::resize(bgr, bgr, cv::Size(c.image_width, c.image_height), 0, 0, cv::INTER_AREA);
  std::vector<unsigned char> bytes;
  if (c.image_encoding == "png") {
    cv::imencode(".png", bgr, bytes);
    return "data:image/png;base64," + base64(bytes);
  }
  cv::imencode(".jpg", bgr, bytes, {cv::IMWRITE_JPEG_QUALITY, c.jpeg_quality});
  return "data:image/jpeg;base64," + base64(bytes);
}

// Where the server is and the request path: the forms the servers and the OpenAI SDKs document.
// http://host:port (the path /v1/chat/completions is added), a base URL with a path
// (http://host:port/v1, .../openai/v1: /chat/completions is added), or the full endpoint
// (.../chat/completions, used as it is).
struct Endpoint {
  std::string origin;  // scheme://host:port
  std::string path;
};

Endpoint parse_url(std::string url) {
  while (!url.empty() && url.back() == '/') url.pop_back();
  static const std::regex form(R"(^(https?)://([^/?#\s]+)(/[^?#\s]*)?$)");
  std::smatch m;
  if (!std::regex_match(url, m, form))
    throw std::invalid_argument("url '" + url + "' is not http://host[:port][/path] or https://...");
  Endpoint e{m[1].str() + "://" + m[2].str(), m[3].str()};
  const std::string tail = "/chat/completions";
  if (e.path.empty()) e.path = "/v1" + tail;
  else if (e.path.size() < tail.size() || e.path.compare(e.path.size() - tail.size(), tail.size(), tail) != 0)
    e.path += tail;
  return e;
}

// A data file named relative to the config: beside the config, in its configs/ folder, in the
// installed share/densereward/configs next to this plugin (lib/densereward/plugins/), or in the
// source tree the plugin was built from.
std::string find_data_file(const std::string& given, const std::string& base_dir, const std::string& key) {
  namespace fs = std::filesystem;
  std::vector<fs::path> tried;
  if (!given.empty() && given[0] == '/') {
    tried = {given};
  } else {
    tried = {fs::path(base_dir) / given, fs::path(base_dir) / "configs" / given};
    Dl_info info{};
    if (::dladdr(reinterpret_cast<void*>(&find_data_file), &info) && info.dli_fname)
      tried.push_back(fs::absolute(info.dli_fname).parent_path() / ".." / ".." / ".." / "share" / "densereward" /
                      "configs" / given);
    tried.push_back(fs::path(DENSEREWARD_CONFIG_DIR) / given);
  }
  std::error_code ec;
  for (const fs::path& p : tried)
    if (fs::is_regular_file(p, ec)) return p.lexically_normal().string();
  std::string list;
  for (const fs::path& p : tried) list += (list.empty() ? "" : ", ") + p.lexically_normal().string();
  throw std::invalid_argument(key + " '" + given + "' cannot be read (tried " + list + ")");
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class OpenAiVlmScorer final : public Scorer {
 public:
  using Interface = Scorer;
  static constexpr const char* kName = "openai_vlm";
  static constexpr const char* kDoc = "a VLM behind an OpenAI-compatible chat-completions server (vLLM, SGLang, llama.cpp)";
  static ParamList declare_params() {
    return {param_string("url", "",
                         "server: http(s)://host:port, a base URL such as .../v1, or the full .../chat/completions "
                         "(default: $DENSEREWARD_VLM_URL, else http://127.0.0.1:8000)"),
            param_string("model", "", "model name (default: $DENSEREWARD_VLM_MODEL, else 'densereward')"),
            param_string("api_key_env", "OPENAI_API_KEY", "environment variable holding the API key (may be unset)"),
            param_string("contract", "",
                         "the reward-model contract `export swift` wrote beside its JSONL (<name>.contract.json), "
                         "relative to the config file: prompt, history, image encoding and size come from it"),
            param_string("prompt_file", kDefaultPrompt, "system prompt, relative to the config file (or the installed configs)"),
            param_int("history", 2, 0, 3, "history frames sent before the current one"),
            param_double("history_stride", 0.2, 0.001, 60.0, "seconds between history frames"),
            param_string("image_encoding", "jpeg", "jpeg (quality 92, as `export swift` writes) or png"),
            param_string("ca_file", "", "PEM file of the certificate authorities to trust for https (default: the system's)"),
            param_bool("verify_tls", true, "verify the https server's certificate"),
            param_double("timeout", 30.0, 0.1, 3600.0, "seconds to wait for one answer"),
            param_int("retries", 2, 0, 20, "retries after a network error, 429 or 5xx"),
            param_int("concurrency", 4, 1, 256, "requests in flight for a batch"),
            param_int("max_tokens", 8, 1, 4096, "answer length limit")};
  }

  explicit OpenAiVlmScorer(const Params& p)
      : timeout_(p.get_double("timeout")), retries_(static_cast<int>(p.get_int("retries"))),
        concurrency_(static_cast<int>(p.get_int("concurrency"))), max_tokens_(static_cast<int>(p.get_int("max_tokens"))),
        verify_tls_(p.get_bool("verify_tls")) {
    std::string url = p.get_string("url");
    if (url.empty()) url = env("DENSEREWARD_VLM_URL", "http://127.0.0.1:8000");
    endpoint_ = parse_url(url);
    model_ = p.get_string("model");
    if (model_.empty()) model_ = env("DENSEREWARD_VLM_MODEL", "densereward");
    key_ = env(p.get_string("api_key_env").c_str(), "");
    if (!p.get_string("ca_file").empty()) ca_file_ = find_data_file(p.get_string("ca_file"), p.base_dir, "ca_file");

    // What the settings say; a contract, when given, governs, and a setting changed from its
    // default that contradicts it is an error.
    VlmContract mine;
    mine.history = static_cast<int>(p.get_int("history"));
    mine.history_stride = p.get_double("history_stride");
    mine.image_encoding = p.get_string("image_encoding");
    if (mine.image_encoding != "jpeg" && mine.image_encoding != "png")
      throw std::invalid_argument("image_encoding '" + mine.image_encoding + "' is neither jpeg nor png");
    const std::string prompt_file = p.get_string("prompt_file");
    if (p.get_string("contract").empty()) {
      mine.system_prompt = VlmContract::trim_prompt(read_text(find_data_file(prompt_file, p.base_dir, "prompt_file")));
      mine.camera = "";  // the caller's camera
      contract_ = mine;
      return;
    }
    const std::string path = find_data_file(p.get_string("contract"), p.base_dir, "contract");
    try {
      contract_ = VlmContract::load(path);
    } catch (const std::runtime_error& e) {
      throw std::invalid_argument(e.what());
    }
    VlmContract set = contract_;  // the contract with the settings changed from their defaults
    if (mine.history != 2) set.history = mine.history;
    if (std::abs(mine.history_stride - kDefaultHistoryStride) > 1e-12) set.history_stride = mine.history_stride;
    if (mine.image_encoding != "jpeg") set.image_encoding = mine.image_encoding;
    if (prompt_file != kDefaultPrompt)
      set.system_prompt = VlmContract::trim_prompt(read_text(find_data_file(prompt_file, p.base_dir, "prompt_file")));
    const std::vector<std::string> diff = set.differences(contract_);
    if (!diff.empty()) {
      std::string text;
      for (const std::string& d : diff) text += (text.empty() ? "" : ", ") + d;
      throw std::invalid_argument("the settings contradict the model's contract '" + path + "': " + text +
                                  "; leave them out to use the contract's");
    }
  }

  int history_length() const override { return contract_.history; }
  double history_stride() const override { return contract_.history_stride; }
  std::vector<std::string> cameras() const override {
    return contract_.camera.empty() ? std::vector<std::string>{} : std::vector<std::string>{contract_.camera};
  }
  int preferred_image_size() const override {
    return contract_.image_width == contract_.image_height ? contract_.image_width : 0;
  }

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
    auto image = [&](const ImageView& im) {
      content.push_back({{"type", "image_url"}, {"image_url", {{"url", image_data_url(im, contract_)}}}});
    };
    for (const ImageView& h : in.history) image(h);
    image(in.current);
    content.push_back({{"type", "text"}, {"text", VlmContract::user_text(in.instruction)}});
    const json body = {{"model", model_},
                       {"messages", json::array({{{"role", "system"}, {"content", contract_.system_prompt}},
                                                 {{"role", "user"}, {"content", content}}})},
                       {"temperature", 0},
                       {"max_tokens", max_tokens_}};
    const std::string text = body.dump();
    httplib::Client client(endpoint_.origin);
    if (!ca_file_.empty()) client.set_ca_cert_path(ca_file_.c_str());
    client.enable_server_certificate_verification(verify_tls_);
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
      auto res = client.Post(endpoint_.path, headers, text, "application/json");
      if (!res) {
        last = "no answer from " + endpoint_.origin + endpoint_.path + " (" + httplib::to_string(res.error()) + ")";
        continue;
      }
      if (res->status == 429 || res->status >= 500) {
        last = "server answered HTTP " + std::to_string(res->status);
        continue;
      }
      if (res->status != 200)
        return Status::error("server answered HTTP " + std::to_string(res->status) + " for " + endpoint_.path + ": " +
                             res->body.substr(0, 200));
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

  static constexpr const char* kDefaultPrompt = "prompts/reward_prompt.txt";
  double timeout_;
  int retries_, concurrency_, max_tokens_;
  bool verify_tls_;
  Endpoint endpoint_;
  std::string model_, key_, ca_file_;
  VlmContract contract_;
};

}  // namespace

DENSEREWARD_PLUGIN("openai_vlm", "0.1.0", OpenAiVlmScorer)
