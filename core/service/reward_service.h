// The reward service: any scorer over HTTP on loopback, for Python RL stacks (RLinf, DSRL,
// LeRobot). JSON in and out:
//
//   GET  /health       {"status": "ok", "scorer": NAME}
//   GET  /describe     {"scorer": NAME, "history_length": H, "history_stride_s": S,
//                       "cameras": [NAME, ...], "limits": {...}}
//   POST /score        {"instruction": TEXT, "frames": [BASE64_IMAGE, ...], "times": [SECONDS, ...],
//                       "cameras": {NAME: [BASE64_IMAGE, ...]}, "frame_index": T,
//                       "episode_length": N}        -> {"reward": R}
//                      frames: oldest first, current last (PNG or JPEG, base64). With "times" (one
//                      per frame, ascending) the service picks the history by time, as training and
//                      MPC do (densereward/history.h); without, the frames before the current one
//                      are the history, the earliest repeated when fewer were sent. "cameras"
//                      holds, for a scorer that sees several cameras, the other cameras' frames
//                      (as many as "frames", at the same times).
//   POST /score_batch  {"items": [ITEM, ...]}        -> {"rewards": [R or null], "errors": [null or TEXT]}
//
// "frame_index" and "episode_length" come together, with 0 <= frame_index < episode_length.
// Every reward returned is in [0, 1]: a scorer's value outside it is reported as that item's error.
// Bad requests (not JSON, JSON nested deeper than max_json_depth, missing fields, bad base64, images
// that are not PNG or JPEG or are oversized, too many items, a frame index outside its episode) get
// HTTP 400 with {"error": TEXT}; a body over the size limit, or images that decode to more pixels
// than max_request_pixels (counted from their headers, before anything is decoded), 413; a request
// without the bearer token (when one is set) 401; a score request beyond `threads` in flight, or
// one whose pixels do not fit what max_pixels_in_flight leaves, 429 with Retry-After; an unknown
// path 404. Every 4xx and 5xx carries {"error": TEXT}. Images are decoded only for a scorer that
// reads them (Scorer::needs_images); for the others their headers are checked and nothing more.
// Slow clients cost their own connection only: a connection has request_timeout_s to send each
// request whole, and while more than max_waiting connections are sending (or idle between
// requests), those that have waited longest, over half a second, are cut; both get 408 and are closed.
// The listen queue is long enough that a flood of connections waits to be answered (429 when over
// the limits) instead of being reset. The server binds 127.0.0.1 unless told otherwise, takes no
// file path from a client, and keeps serving after any bad request.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "densereward/scorer.h"

namespace densereward {

struct ServiceOptions {
  std::string host = "127.0.0.1";
  int port = 8000;              // 0: any free port
  size_t max_body_bytes = 64u << 20;
  int max_batch = 256;
  int max_image_side = 2048;
  int max_json_depth = 32;                      // arrays and objects nested in a body
  long long max_request_pixels = 1LL << 25;     // decoded pixels of one request (33.5 M: about 100 MB of RGB)
  long long max_pixels_in_flight = 1LL << 26;   // decoded pixels of all requests at once
  int threads = 4;              // requests scored at once; more in flight get 429
  int max_connections = 128;    // connections served at once, one thread each; more wait to be accepted
  int max_waiting = 32;         // connections sending a request (or idle) at once before the longest are cut
  double request_timeout_s = 10;  // time a connection has to send one whole request
  std::string token;        // when set, every request needs "Authorization: Bearer <token>" (else 401)
};

// Throws ConfigError naming the option's `serve` flag when a value is out of its range.
void check_service_options(const ServiceOptions& options);

// True for 127.0.0.0/8, ::1 and "localhost".
bool is_loopback_host(const std::string& host);

class RewardService {
 public:
  RewardService(Scorer& scorer, std::string scorer_name, ServiceOptions options);
  ~RewardService();
  RewardService(const RewardService&) = delete;
  RewardService& operator=(const RewardService&) = delete;

  // Binds; returns the port (the chosen one when options.port is 0). Throws RunError.
  int bind();
  // Serves until stop() (from a signal handler or another thread).
  void listen();
  void stop();
  // Serves one connection on a socket already connected (one end of a socketpair, say) as the
  // listening loop serves each it accepts, then closes it. For the whole-request fuzz harness.
  void serve_connection(int socket);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// One item of a score request, decoded; owns the pixels `input`'s views point at. Undecoded images
// (a scorer that reads none) are empty.
struct ScoreRequestItem {
  std::vector<Image> frames;
  std::vector<std::vector<Image>> more;  // the scorer's other cameras, in its order
  ScoreInput input;
  std::vector<size_t> past;  // which frames are the history, oldest first
};

// What a request's frames are turned into: the scorer's history and cameras.
struct RequestShape {
  int history = 0;
  double stride = kDefaultHistoryStride;  // seconds
  std::vector<std::string> cameras;       // the scorer's; the first is "frames"
  static RequestShape of(const Scorer& s) { return {s.history_length(), s.history_stride(), s.cameras()}; }
};

// A bad request: its text is the answer's "error", `status` its HTTP status (400, 413 or 429).
struct BadScoreRequest : std::runtime_error {
  explicit BadScoreRequest(const std::string& what, int status_code = 400) : std::runtime_error(what), status(status_code) {}
  int status;
};

// Parses the body of /score (batch false: one item) or /score_batch, within the options' limits,
// giving each item `history` history frames. Every image's header is read first; with `decode`, the
// pixels they state must be within max_request_pixels (else 413), `before_decoding` (when given) is
// told the total and may refuse by throwing BadScoreRequest, and then they are decoded. Without,
// the images stay empty. Throws BadScoreRequest.
std::vector<ScoreRequestItem> parse_score_request(const std::string& body, bool batch, const RequestShape& shape,
                                                 const ServiceOptions& options, bool decode = true,
                                                 const std::function<void(long long pixels)>& before_decoding = {});

// The format and size a PNG or JPEG says it has, read from its header without decoding it;
// nullopt for anything else (or a header cut short).
struct ImageHeader {
  std::string format;  // "PNG" or "JPEG"
  long long width = 0, height = 0;
};
std::optional<ImageHeader> image_header(const std::string& bytes);

// Standard base64 (RFC 4648, padding optional). Returns false on a character outside the alphabet.
bool base64_decode(const std::string& text, std::string& bytes);

}  // namespace densereward
