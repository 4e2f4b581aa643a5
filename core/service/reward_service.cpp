#include "core/service/reward_service.h"

#include <httplib.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <mutex>
#include <optional>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/common/errors.h"
#include "core/common/json.h"
#include "densereward/number_text.h"

namespace densereward {
namespace {

using json = densereward::Json;  // ordered: keys stay in the order they are set

struct BadRequest {
  std::string message;
};

using Item = ScoreRequestItem;

std::string too_large(const std::string& where, long long w, long long h, int max_side) {
  return where + " is " + std::to_string(w) + "x" + std::to_string(h) + ", larger than the limit of " +
         std::to_string(max_side) + " px per side";
}

Image decode_image(const std::string& b64, int max_side, const std::string& where) {
  std::string bytes;
  if (!base64_decode(b64, bytes)) throw BadRequest{where + " is not valid base64"};
  // The size the header claims, checked before decoding: OpenCV refuses an image of more pixels
  // than its limit with no reason given, which would read as "not an image".
  const std::optional<ImageHeader> header = image_header(bytes);
  if (header && (header->width > max_side || header->height > max_side))
    throw BadRequest{too_large(where, header->width, header->height, max_side)};
  std::vector<std::uint8_t> buf(bytes.begin(), bytes.end());
  cv::Mat bgr;
  try {
    bgr = cv::imdecode(buf, cv::IMREAD_COLOR);
  } catch (const cv::Exception&) {
  }
  if (bgr.empty())
    throw BadRequest{header ? where + " is a " + header->format + " image of " + std::to_string(header->width) + "x" +
                                  std::to_string(header->height) + " that cannot be decoded (damaged or cut short)"
                            : where + " is not a PNG or JPEG image"};
  if (bgr.cols > max_side || bgr.rows > max_side) throw BadRequest{too_large(where, bgr.cols, bgr.rows, max_side)};
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  Image im;
  im.width = rgb.cols;
  im.height = rgb.rows;
  im.pixels.assign(rgb.data, rgb.data + rgb.total() * 3);
  return im;
}

std::vector<Image> decode_frames(const json& list, int max_side, const std::string& where) {
  std::vector<Image> out;
  for (size_t k = 0; k < list.size(); ++k) {
    if (!list[k].is_string()) throw BadRequest{where + "[" + std::to_string(k) + "] must be a string"};
    out.push_back(decode_image(list[k].get<std::string>(), max_side, where + "[" + std::to_string(k) + "]"));
  }
  return out;
}

void parse_item(const json& j, const RequestShape& shape, int max_side, const std::string& where, Item& item) {
  if (!j.is_object()) throw BadRequest{where + " must be a JSON object"};
  if (!j.contains("instruction") || !j["instruction"].is_string())
    throw BadRequest{where + ": missing string field 'instruction'"};
  if (!j.contains("frames") || !j["frames"].is_array() || j["frames"].empty())
    throw BadRequest{where + ": missing field 'frames' (a non-empty list of base64 images, current last)"};
  item.frames = decode_frames(j["frames"], max_side, where + ".frames");
  const size_t n = item.frames.size();
  for (size_t c = 1; c < shape.cameras.size(); ++c) {
    const std::string& name = shape.cameras[c];
    if (!j.contains("cameras") || !j["cameras"].is_object() || !j["cameras"].contains(name) ||
        !j["cameras"][name].is_array())
      throw BadRequest{where + ": the scorer sees cameras " + shape.cameras[0] + " ('frames') and " + name +
                       "; missing field 'cameras." + name + "' (a list of base64 images like 'frames')"};
    item.more.push_back(decode_frames(j["cameras"][name], max_side, where + ".cameras." + name));
    if (item.more.back().size() != n)
      throw BadRequest{where + ".cameras." + name + " has " + std::to_string(item.more.back().size()) +
                       " images, 'frames' has " + std::to_string(n)};
  }
  // History: by time when the request gives the frames' times, else the frames before the current
  // one (the earliest repeated when fewer were sent).
  std::vector<size_t> past;
  if (j.contains("times")) {
    const json& t = j["times"];
    if (!t.is_array() || t.size() != n)
      throw BadRequest{where + ".times must be a list of " + std::to_string(n) + " numbers (one per frame)"};
    std::vector<double> times;
    for (size_t k = 0; k < n; ++k) {
      if (!t[k].is_number() || !std::isfinite(t[k].get<double>()) || (k > 0 && t[k].get<double>() < times.back()))
        throw BadRequest{where + ".times[" + std::to_string(k) + "] must be a finite number, not below the one before"};
      times.push_back(t[k].get<double>());
    }
    past = history_frames(times, n - 1, shape.history, shape.stride);
  } else {
    for (int k = shape.history; k >= 1; --k) past.push_back(static_cast<size_t>(std::max(0, static_cast<int>(n) - 1 - k)));
  }
  item.input.instruction = j["instruction"].get<std::string>();
  item.input.current = item.frames.back().view();
  for (size_t i : past) item.input.history.push_back(item.frames[i].view());
  for (const std::vector<Image>& cam : item.more) {
    CameraFrames& f = item.input.more.emplace_back();
    for (size_t i : past) f.history.push_back(cam[i].view());
    f.current = cam.back().view();
  }
  // Where the frame lies in its episode: both fields or neither (a scorer that reads them, such as
  // time_linear, answers "episode length unknown" without them), 0 <= frame_index < episode_length.
  const bool has_index = j.contains("frame_index"), has_length = j.contains("episode_length");
  if (has_index != has_length)
    throw BadRequest{where + (has_index ? ": 'frame_index' needs 'episode_length'" : ": 'episode_length' needs 'frame_index'") +
                     " (the frame's place in its episode: both or neither)"};
  if (has_index) {
    const json& length = j["episode_length"];
    const json& index = j["frame_index"];
    if (!length.is_number_integer() || length.get<long long>() < 1 || length.get<long long>() > (1LL << 30))
      throw BadRequest{where + ".episode_length must be a whole number of frames, at least 1"};
    if (!index.is_number_integer() || index.get<long long>() < 0 || index.get<long long>() >= length.get<long long>())
      throw BadRequest{where + ".frame_index must be a whole number in [0, episode_length) = [0, " +
                       std::to_string(length.get<long long>()) + ")"};
    item.input.frame_index = index.get<int>();
    item.input.episode_length = length.get<int>();
  }
}

// A scorer's answer as the service returns it: the Scorer contract promises [0, 1]; a value outside
// it (or not finite) is the scorer's error, reported as such rather than passed on or clipped.
Result<double> checked_reward(const Result<double>& r) {
  if (!r) return r;
  if (!std::isfinite(*r) || *r < 0.0 || *r > 1.0)
    return Status::error("the scorer returned " + number_text(*r) + ", outside [0, 1]");
  return r;
}

// The text of an error status whose body httplib left empty (it answers 413 and 404 itself).
std::string status_message(int status, const ServiceOptions& o) {
  switch (status) {
    case 413: return "the body is larger than the limit of " + std::to_string(o.max_body_bytes) + " bytes";
    case 404: return "no such endpoint; the service answers GET /health, GET /describe, POST /score, POST /score_batch";
    case 405: return "method not allowed; /score and /score_batch take POST, /health and /describe GET";
    default: return "HTTP " + std::to_string(status);
  }
}

void reply(httplib::Response& res, int status, const json& body) {
  res.status = status;
  res.set_content(json_text(body), "application/json");
}

}  // namespace

std::vector<ScoreRequestItem> parse_score_request(const std::string& text, bool batch, const RequestShape& shape,
                                                 const ServiceOptions& o) {
  try {
    json body;
    try {
      body = json::parse(text);
    } catch (const json::exception& e) {  // parse_error, and out_of_range for a number like 1E400
      throw BadRequest{std::string("the body is not JSON: ") + e.what()};
    }
    std::vector<json> raw;
    if (batch) {
      if (!body.is_object() || !body.contains("items") || !body["items"].is_array())
        throw BadRequest{"missing field 'items' (a list of score requests)"};
      if (body["items"].size() > static_cast<size_t>(o.max_batch))
        throw BadRequest{"the batch has " + std::to_string(body["items"].size()) + " items, more than the limit of " +
                         std::to_string(o.max_batch)};
      for (const json& j : body["items"]) raw.push_back(j);
    } else {
      raw.push_back(body);
    }
    std::vector<Item> items(raw.size());
    for (size_t i = 0; i < raw.size(); ++i)
      parse_item(raw[i], shape, o.max_image_side, batch ? "items[" + std::to_string(i) + "]" : "request", items[i]);
    return items;
  } catch (const BadRequest& e) {
    throw BadScoreRequest(e.message);
  }
}

std::optional<ImageHeader> image_header(const std::string& b) {
  // Written here because OpenCV 4.6 has no call that reads only a header (imdecode decodes the
  // whole image); both layouts are fixed by their specifications (PNG's IHDR, JPEG's SOFn).
  const auto byte = [&](size_t i) { return static_cast<unsigned char>(b[i]); };
  const auto be16 = [&](size_t i) { return (static_cast<long long>(byte(i)) << 8) | byte(i + 1); };
  const auto be32 = [&](size_t i) { return (be16(i) << 16) | be16(i + 2); };
  static const std::string png_signature = "\x89PNG\r\n\x1a\n";
  if (b.size() >= 24 && b.compare(0, 8, png_signature) == 0 && b.compare(12, 4, "IHDR") == 0)
    return ImageHeader{"PNG", be32(16), be32(20)};
  if (b.size() < 4 || byte(0) != 0xFF || byte(1) != 0xD8) return std::nullopt;
  // JPEG: segments after SOI, each FF marker then a big-endian length that counts itself; the
  // frame header (SOF0..SOF15 but DHT C4, JPG C8, DAC CC) holds precision, height, width.
  size_t i = 2;
  while (i + 4 <= b.size()) {
    if (byte(i) != 0xFF) return std::nullopt;
    const unsigned marker = byte(i + 1);
    if (marker == 0xFF) {  // fill byte
      ++i;
      continue;
    }
    if (marker == 0x01 || (marker >= 0xD0 && marker <= 0xD7)) {  // markers without a length
      i += 2;
      continue;
    }
    const long long length = be16(i + 2);
    if (marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC) {
      if (length < 7 || i + 9 > b.size()) return std::nullopt;
      return ImageHeader{"JPEG", be16(i + 7), be16(i + 5)};
    }
    if (marker == 0xD9 || marker == 0xDA || length < 2) return std::nullopt;  // end or scan before a frame header
    i += 2 + static_cast<size_t>(length);
  }
  return std::nullopt;
}

bool base64_decode(const std::string& in, std::string& out) {
  // Written here because neither OpenCV nor nlohmann_json decodes base64, and a 20-line
  // decoder is simpler than another dependency.
  static const auto table = [] {
    std::array<int, 256> t{};
    t.fill(-1);
    const std::string a = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    for (size_t i = 0; i < a.size(); ++i) t[static_cast<unsigned char>(a[i])] = static_cast<int>(i);
    return t;
  }();
  out.clear();
  unsigned value = 0;
  int bits = 0;
  size_t padding = 0;
  for (unsigned char c : in) {
    if (c == '=') {
      ++padding;
      continue;
    }
    if (c == '\n' || c == '\r') continue;
    if (padding > 0 || table[c] < 0) return false;  // data after padding, or not in the alphabet
    value = (value << 6) | static_cast<unsigned>(table[c]);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<char>((value >> bits) & 0xFF));
    }
  }
  return padding <= 2;
}

struct RewardService::Impl {
  Scorer& scorer;
  std::string name;
  ServiceOptions o;
  httplib::Server server;
  std::mutex scorer_mutex;  // a scorer serves one thread at a time
  std::atomic<int> in_flight{0};
  Impl(Scorer& s, std::string n, ServiceOptions opt) : scorer(s), name(std::move(n)), o(std::move(opt)) {}
};

RewardService::RewardService(Scorer& scorer, std::string name, ServiceOptions options)
    : impl_(std::make_unique<Impl>(scorer, std::move(name), std::move(options))) {
  Impl& im = *impl_;
  im.server.set_payload_max_length(im.o.max_body_bytes);
  // OpenCV refuses to decode images of more pixels than this (it reads the header first), so a
  // small PNG claiming 60000 x 60000 pixels is refused before the side check, not decoded.
  const std::string pixels = std::to_string(static_cast<long long>(im.o.max_image_side) * im.o.max_image_side);
  ::setenv("OPENCV_IO_MAX_IMAGE_PIXELS", pixels.c_str(), 0);
  // A few threads more than the scoring limit, so that requests beyond it are answered (429)
  // rather than left waiting in the accept queue.
  const int threads = im.o.threads + 4;
  im.server.new_task_queue = [threads] { return new httplib::ThreadPool(static_cast<size_t>(threads)); };
  if (!im.o.token.empty())
    im.server.set_pre_routing_handler([&im](const httplib::Request& req, httplib::Response& res) {
      const std::string expected = "Bearer " + im.o.token;
      const std::string given = req.get_header_value("Authorization");
      // Compared in time that depends only on the lengths, not on where they first differ.
      unsigned diff = given.size() == expected.size() ? 0u : 1u;
      for (size_t i = 0; i < given.size() && i < expected.size(); ++i)
        diff |= static_cast<unsigned>(given[i] ^ expected[i]);
      if (diff == 0) return httplib::Server::HandlerResponse::Unhandled;
      res.set_header("WWW-Authenticate", "Bearer");
      reply(res, 401, {{"error", "this service needs 'Authorization: Bearer <token>'"}});
      return httplib::Server::HandlerResponse::Handled;
    });
  im.server.set_error_handler(
      httplib::Server::HandlerWithResponse([&im](const httplib::Request&, httplib::Response& res) {
        if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;  // ours, with its message
        reply(res, res.status, {{"error", status_message(res.status, im.o)}});
        return httplib::Server::HandlerResponse::Handled;
      }));
  im.server.Get("/health", [&im](const httplib::Request&, httplib::Response& res) {
    reply(res, 200, {{"status", "ok"}, {"scorer", im.name}});
  });
  im.server.Get("/describe", [&im](const httplib::Request&, httplib::Response& res) {
    reply(res, 200,
          {{"scorer", im.name},
           {"history_length", im.scorer.history_length()},
           {"history_stride_s", im.scorer.history_stride()},
           {"cameras", im.scorer.cameras()},
           {"limits", {{"max_body_bytes", im.o.max_body_bytes}, {"max_batch", im.o.max_batch},
                       {"max_image_side", im.o.max_image_side}, {"max_in_flight", im.o.threads}}},
           {"auth", im.o.token.empty() ? "none" : "bearer"}});
  });
  auto handle = [&im](const httplib::Request& req, httplib::Response& res, bool batch) {
    struct InFlight {
      std::atomic<int>& n;
      const int now;
      explicit InFlight(std::atomic<int>& c) : n(c), now(++c) {}
      ~InFlight() { --n; }
    } guard(im.in_flight);
    if (guard.now > im.o.threads)
      return reply(res, 429, {{"error", "more than " + std::to_string(im.o.threads) +
                                            " requests in flight; retry shortly"}});
    try {
      std::vector<Item> items;
      try {
        items = parse_score_request(req.body, batch, RequestShape::of(im.scorer), im.o);
      } catch (const BadScoreRequest& e) {
        throw BadRequest{e.what()};
      }
      std::vector<ScoreInput> inputs;
      for (const Item& it : items) inputs.push_back(it.input);
      std::vector<Result<double>> scores;
      {
        std::lock_guard<std::mutex> lock(im.scorer_mutex);
        scores = im.scorer.score_batch(inputs);
      }
      for (Result<double>& s : scores) s = checked_reward(s);
      if (!batch) {
        if (!scores[0]) return reply(res, 422, {{"error", "the scorer failed: " + scores[0].message()}});
        return reply(res, 200, {{"reward", *scores[0]}});
      }
      json rewards = json::array(), errors = json::array();
      for (const auto& s : scores) {
        rewards.push_back(s ? json(*s) : json(nullptr));
        errors.push_back(s ? json(nullptr) : json(s.message()));
      }
      reply(res, 200, {{"rewards", rewards}, {"errors", errors}});
    } catch (const BadRequest& e) {
      reply(res, 400, {{"error", e.message}});
    } catch (const std::exception& e) {
      reply(res, 500, {{"error", e.what()}});
    }
  };
  im.server.Post("/score", [handle](const httplib::Request& q, httplib::Response& r) { handle(q, r, false); });
  im.server.Post("/score_batch", [handle](const httplib::Request& q, httplib::Response& r) { handle(q, r, true); });
}

RewardService::~RewardService() { stop(); }

int RewardService::bind() {
  Impl& im = *impl_;
  const int port = im.o.port == 0 ? im.server.bind_to_any_port(im.o.host.c_str())
                                  : (im.server.bind_to_port(im.o.host.c_str(), im.o.port) ? im.o.port : -1);
  if (port <= 0)
    throw RunError("cannot listen on " + im.o.host + ":" + std::to_string(im.o.port) + " (in use, or not an address of this machine)");
  return port;
}

void RewardService::listen() { impl_->server.listen_after_bind(); }
void RewardService::stop() { impl_->server.stop(); }

}  // namespace densereward
