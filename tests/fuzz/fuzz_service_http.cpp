// The reward service on whole HTTP requests, not only their bodies: the bytes are what a client
// sent on one connection (a request line, headers, a body, perhaps more requests after it),
// served by the real server code (httplib's request parsing, the deadline stream, the routes, the
// parser, the decoding) over a socketpair, with a scorer that reads images (history 2, two
// cameras). Each answer must be an HTTP response of a status the service documents; never a
// crash, a hang, or a 500. FUZZ_SERVICE_HTTP_PRINT=1 prints the statuses.
#include <sys/socket.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <set>
#include <string>

#include "core/service/reward_service.h"

using namespace densereward;

namespace {

class ImageScorer final : public Scorer {
 public:
  [[nodiscard]] int history_length() const override { return 2; }
  [[nodiscard]] std::vector<std::string> cameras() const override { return {"exterior", "wrist"}; }
  Result<double> score(const ScoreInput& in) override {
    if (in.current.width <= 0 || in.current.height <= 0 || in.history.size() != 2 || in.more.size() != 1) std::abort();
    return 0.5;
  }
};

RewardService& service() {
  static ImageScorer scorer;
  static RewardService s = [] {
    ServiceOptions o;
    o.max_batch = 8;
    o.max_image_side = 64;
    o.max_body_bytes = 1 << 16;
    o.max_request_pixels = 64 * 64 * 16;
    o.max_pixels_in_flight = o.max_request_pixels;
    o.request_timeout_s = 1;
    o.token = "fuzz-token";  // the first connection's inputs without it get 401
    return RewardService(scorer, "image", o);
  }();
  return s;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  if (size > (1 << 16)) return 0;
  int fds[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM, 0, fds) != 0) std::abort();
  const int big = 1 << 20;
  ::setsockopt(fds[0], SOL_SOCKET, SO_SNDBUF, &big, sizeof(big));
  ::setsockopt(fds[1], SOL_SOCKET, SO_SNDBUF, &big, sizeof(big));
  for (size_t sent = 0; sent < size;) {
    const ssize_t n = ::send(fds[0], data + sent, size - sent, MSG_NOSIGNAL);
    if (n <= 0) std::abort();
    sent += static_cast<size_t>(n);
  }
  ::shutdown(fds[0], SHUT_WR);
  service().serve_connection(fds[1]);  // closes fds[1]
  std::string answer;
  char buf[4096];
  for (ssize_t n; (n = ::recv(fds[0], buf, sizeof(buf), 0)) > 0;) answer.append(buf, static_cast<size_t>(n));
  ::close(fds[0]);
  // The answer is a sequence of well-formed responses, each of a status the service documents.
  static const std::set<int> documented = {200, 400, 401, 404, 405, 408, 413, 414, 422, 429, 431};
  for (size_t at = 0; at < answer.size();) {
    const size_t end = answer.find("\r\n\r\n", at);
    if (answer.compare(at, 9, "HTTP/1.1 ") != 0 || end == std::string::npos) {
      std::fprintf(stderr, "not an HTTP response: %s\n", answer.substr(at, 200).c_str());
      std::abort();
    }
    const int status = std::atoi(answer.substr(at + 9, 3).c_str());
    if (std::getenv("FUZZ_SERVICE_HTTP_PRINT") != nullptr) std::fprintf(stderr, "%d ", status);
    if (documented.count(status) == 0) {
      std::fprintf(stderr, "undocumented status: %s\n", answer.substr(at, 200).c_str());
      std::abort();
    }
    const std::string head = answer.substr(at, end - at);
    const size_t cl = head.find("Content-Length: ");
    const size_t length = cl == std::string::npos ? 0 : std::strtoul(head.c_str() + cl + 16, nullptr, 10);
    // The answer to a HEAD request states its body's length and sends none: the next response
    // follows its headers at once.
    const size_t next = end + 4 + length;
    const bool bodiless = answer.compare(end + 4, 9, "HTTP/1.1 ") == 0 &&
                          (next >= answer.size() || answer.compare(next, 9, "HTTP/1.1 ") != 0);
    at = bodiless ? end + 4 : next;
  }
  return 0;
}
