#include "core/service/reward_service.h"

#include <httplib.h>

#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <cstdlib>
#include <mutex>
#include <optional>
#include <thread>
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
using Clock = std::chrono::steady_clock;

std::string too_large(const std::string& where, long long w, long long h, int max_side) {
  return where + " is " + std::to_string(w) + "x" + std::to_string(h) + ", larger than the limit of " +
         std::to_string(max_side) + " px per side";
}

// An image of a request as it arrived: its bytes and what its header says, not yet decoded.
struct PendingImage {
  std::string bytes;
  ImageHeader header;
  std::string where;
  Image* target = nullptr;
};

// Reads an image's header (from the base64 text) and checks its format and size; decoding waits
// until every image of the request is known to fit the pixel budgets.
PendingImage read_image(const std::string& b64, int max_side, const std::string& where) {
  PendingImage p;
  p.where = where;
  if (!base64_decode(b64, p.bytes)) throw BadRequest{where + " is not valid base64"};
  const std::optional<ImageHeader> header = image_header(p.bytes);
  if (!header) throw BadRequest{where + " is not a PNG or JPEG image"};
  if (header->width < 1 || header->height < 1)
    throw BadRequest{where + " is a " + header->format + " image of " + std::to_string(header->width) + "x" +
                     std::to_string(header->height) + " pixels"};
  if (header->width > max_side || header->height > max_side)
    throw BadRequest{too_large(where, header->width, header->height, max_side)};
  p.header = *header;
  return p;
}

void decode_into(const PendingImage& p) {
  std::vector<std::uint8_t> buf(p.bytes.begin(), p.bytes.end());
  cv::Mat bgr;
  try {
    bgr = cv::imdecode(buf, cv::IMREAD_COLOR | cv::IMREAD_IGNORE_ORIENTATION);  // the size its header states
  } catch (const cv::Exception&) {
  }
  // The decoded size must be the one the header claimed (the budgets were counted from it).
  if (bgr.empty() || bgr.cols != p.header.width || bgr.rows != p.header.height)
    throw BadRequest{p.where + " is a " + p.header.format + " image of " + std::to_string(p.header.width) + "x" +
                     std::to_string(p.header.height) + " that cannot be decoded (damaged or cut short)"};
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  Image& im = *p.target;
  im.width = rgb.cols;
  im.height = rgb.rows;
  im.pixels.assign(rgb.data, rgb.data + rgb.total() * 3);
}

// Reads a list of base64 images into `out` (empty images, filled by decode_into later).
void read_frames(const json& list, int max_side, const std::string& where, std::vector<Image>& out,
                 std::vector<PendingImage>& pending) {
  out.assign(list.size(), Image{});
  for (size_t k = 0; k < list.size(); ++k) {
    const std::string at = where + "[" + std::to_string(k) + "]";
    if (!list[k].is_string()) throw BadRequest{at + " must be a string"};
    pending.push_back(read_image(list[k].get<std::string>(), max_side, at));
    pending.back().target = &out[k];
  }
}

void parse_item(const json& j, const RequestShape& shape, int max_side, const std::string& where, Item& item,
                std::vector<PendingImage>& pending) {
  if (!j.is_object()) throw BadRequest{where + " must be a JSON object"};
  if (!j.contains("instruction") || !j["instruction"].is_string())
    throw BadRequest{where + ": missing string field 'instruction'"};
  if (!j.contains("frames") || !j["frames"].is_array() || j["frames"].empty())
    throw BadRequest{where + ": missing field 'frames' (a non-empty list of base64 images, current last)"};
  read_frames(j["frames"], max_side, where + ".frames", item.frames, pending);
  const size_t n = item.frames.size();
  item.more.resize(shape.cameras.empty() ? 0 : shape.cameras.size() - 1);  // sized once: `pending` points into it
  for (size_t c = 1; c < shape.cameras.size(); ++c) {
    const std::string& name = shape.cameras[c];
    if (!j.contains("cameras") || !j["cameras"].is_object() || !j["cameras"].contains(name) ||
        !j["cameras"][name].is_array())
      throw BadRequest{where + ": the scorer sees cameras " + shape.cameras[0] + " ('frames') and " + name +
                       "; missing field 'cameras." + name + "' (a list of base64 images like 'frames')"};
    read_frames(j["cameras"][name], max_side, where + ".cameras." + name, item.more[c - 1], pending);
    if (item.more[c - 1].size() != n)
      throw BadRequest{where + ".cameras." + name + " has " + std::to_string(item.more[c - 1].size()) +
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
  item.past = past;
  item.input.instruction = j["instruction"].get<std::string>();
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

// The input's views onto the item's images (once they hold their pixels).
void connect_views(Item& item) {
  item.input.current = item.frames.back().view();
  item.input.history.clear();
  for (size_t i : item.past) item.input.history.push_back(item.frames[i].view());
  item.input.more.clear();
  for (const std::vector<Image>& cam : item.more) {
    CameraFrames& f = item.input.more.emplace_back();
    for (size_t i : item.past) f.history.push_back(cam[i].view());
    f.current = cam.back().view();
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
                                                 const ServiceOptions& o, bool decode,
                                                 const std::function<void(long long)>& before_decoding) {
  try {
    json body;
    try {
      // nlohmann_json has no depth limit of its own; its parser callback sees each value's depth,
      // and stopping there keeps a body of 50,000 nested '[' from being built at all.
      const int max_depth = o.max_json_depth;
      body = json::parse(text, [max_depth](int depth, json::parse_event_t, json&) {
        if (depth > max_depth)
          throw BadRequest{"the body nests arrays and objects deeper than the limit of " + std::to_string(max_depth) +
                           " levels"};
        return true;
      });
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
    std::vector<PendingImage> pending;
    for (size_t i = 0; i < raw.size(); ++i)
      parse_item(raw[i], shape, o.max_image_side, batch ? "items[" + std::to_string(i) + "]" : "request", items[i],
                 pending);
    if (decode) {
      long long pixels = 0;
      for (const PendingImage& p : pending) pixels += p.header.width * p.header.height;
      if (pixels > o.max_request_pixels)
        throw BadScoreRequest("the request's " + std::to_string(pending.size()) + " images decode to " +
                                  std::to_string(pixels) + " pixels, more than the limit of " +
                                  std::to_string(o.max_request_pixels) + " per request",
                              413);
      if (before_decoding) before_decoding(pixels);
      for (const PendingImage& p : pending) decode_into(p);
    }
    for (Item& item : items) connect_views(item);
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

// (A named namespace: RewardService::Impl, declared in the header, holds these.)
namespace service_detail {

// The connections the server holds, so that slow or idle clients cannot hold them all: whenever
// more than max_waiting connections are waiting for (or still sending) a request, the ones that
// have waited longest, over half a second, are cut by shutting their reading side (checked every
// 100 ms); each one's own thread then answers 408 and closes it.
class ConnectionTable {
 public:
  explicit ConnectionTable(const ServiceOptions& o) : o_(o) {}

  struct Conn {
    int fd = -1;
    Clock::time_point since;  // waiting for a request since
    bool handling = false;    // a whole request arrived and is being answered
    std::atomic<bool> cut{false};
  };

  std::shared_ptr<Conn> open(int sock) {
    auto c = std::make_shared<Conn>();
    c->fd = sock;
    c->since = Clock::now();
    std::lock_guard<std::mutex> lock(m_);
    conns_.push_back(c);
    return c;
  }
  void cut_excess() {
    const auto now = Clock::now();
    std::lock_guard<std::mutex> lock(m_);
    std::vector<Conn*> waiting;
    for (const auto& c : conns_)
      if (!c->handling && !c->cut) waiting.push_back(c.get());
    if (waiting.size() <= static_cast<size_t>(o_.max_waiting)) return;
    std::sort(waiting.begin(), waiting.end(), [](const Conn* a, const Conn* b) { return a->since < b->since; });
    for (size_t i = 0; i + o_.max_waiting < waiting.size(); ++i) {
      if (now - waiting[i]->since < std::chrono::milliseconds(500)) break;
      waiting[i]->cut = true;
      ::shutdown(waiting[i]->fd, SHUT_RD);  // its thread wakes, answers 408, closes
    }
  }
  // Forgotten before its socket is closed, so a cut never reaches a reused descriptor.
  void close(const std::shared_ptr<Conn>& c) {
    std::lock_guard<std::mutex> lock(m_);
    conns_.erase(std::remove(conns_.begin(), conns_.end(), c), conns_.end());
  }
  // The whole request arrived (false: the connection was cut meanwhile).
  bool start_handling(Conn& c) {
    std::lock_guard<std::mutex> lock(m_);
    if (c.cut) return false;
    c.handling = true;
    return true;
  }
  // The answer was written: the connection waits for its next request from now.
  void done_handling(Conn& c) {
    std::lock_guard<std::mutex> lock(m_);
    c.handling = false;
    c.since = Clock::now();
  }

 private:
  const ServiceOptions& o_;
  std::mutex m_;
  std::vector<std::shared_ptr<Conn>> conns_;
};

thread_local ConnectionTable::Conn* current_connection = nullptr;

// One request's reading and its answer's writing on a connection's socket, as httplib's own socket
// stream does it (reads buffered, each read waiting at most httplib's read timeout), plus what it
// lacks: the whole request must arrive by a deadline. A request late or cut is answered 408 here,
// and what httplib writes after that is dropped.
class DeadlineStream : public httplib::Stream {
 public:
  DeadlineStream(int sock, ConnectionTable::Conn& conn, int read_timeout_ms, int write_timeout_ms,
                 const ServiceOptions& o)
      : sock_(sock), conn_(conn), read_ms_(read_timeout_ms), write_ms_(write_timeout_ms), o_(o) {}

  // The next request has request_timeout_s from now to arrive whole.
  void start_request() {
    deadline_ = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o_.request_timeout_s));
  }
  [[nodiscard]] bool buffered() const { return begin_ < end_; }

  bool is_readable() const override {
    if (dead_) return false;
    if (begin_ < end_ || wait(POLLIN, read_ms_)) return true;
    fail_read();
    return false;
  }
  bool is_writable() const override { return !dead_ && wait(POLLOUT, write_ms_); }
  ssize_t read(char* ptr, size_t size) override {
    if (dead_) return -1;
    if (begin_ == end_) {
      if (!wait(POLLIN, read_ms_)) return fail_read();
      const ssize_t n = ::recv(sock_, buffer_.data(), buffer_.size(), 0);
      if (n <= 0) return conn_.cut ? fail_read() : n;
      begin_ = 0;
      end_ = static_cast<size_t>(n);
    }
    const size_t k = std::min(size, end_ - begin_);
    std::memcpy(ptr, buffer_.data() + begin_, k);
    begin_ += k;
    return static_cast<ssize_t>(k);
  }
  ssize_t write(const char* ptr, size_t size) override {
    if (dead_ || !wait(POLLOUT, write_ms_)) return -1;
    return ::send(sock_, ptr, size, MSG_NOSIGNAL);
  }
  void get_remote_ip_and_port(std::string& ip, int& port) const override { address(::getpeername, ip, port); }
  void get_local_ip_and_port(std::string& ip, int& port) const override { address(::getsockname, ip, port); }
  socket_t socket() const override { return sock_; }

 private:
  // Waits for the socket within `ms` and the request's deadline (reading) or `ms` (writing).
  bool wait(short events, int ms) const {
    if (events == POLLIN) {
      const auto left = std::chrono::ceil<std::chrono::milliseconds>(deadline_ - Clock::now()).count();
      if (left <= 0) return false;
      ms = static_cast<int>(std::min<long long>(ms, left));
    }
    pollfd p{sock_, events, 0};
    int r = 0;
    while ((r = ::poll(&p, 1, ms)) < 0 && errno == EINTR) {
    }
    return r > 0;
  }
  // A read that failed because the request came too slowly (or was cut): 408 with the reason.
  ssize_t fail_read() const {
    const bool late = Clock::now() + std::chrono::milliseconds(1) >= deadline_;  // (poll's clock may round)
    if (!late && !conn_.cut) return -1;  // httplib's own read timeout, or the peer went away
    const std::string why = conn_.cut ? "more than " + std::to_string(o_.max_waiting) +
                                            " connections were waiting for a request, and this one had waited longest"
                                      : "no whole request arrived within the limit of " +
                                            number_text(o_.request_timeout_s) + " s";
    const std::string body = json_text(json{{"error", why}});
    const std::string answer = "HTTP/1.1 408 Request Timeout\r\nContent-Type: application/json\r\nContent-Length: " +
                               std::to_string(body.size()) + "\r\nConnection: close\r\n\r\n" + body;
    if (wait(POLLOUT, write_ms_)) (void)::send(sock_, answer.data(), answer.size(), MSG_NOSIGNAL);
    dead_ = true;
    return -1;
  }
  void address(int (*get)(int, sockaddr*, socklen_t*), std::string& ip, int& port) const {
    sockaddr_storage a{};
    socklen_t len = sizeof(a);
    std::array<char, NI_MAXHOST> host{};
    std::array<char, NI_MAXSERV> serv{};
    if (get(sock_, reinterpret_cast<sockaddr*>(&a), &len) == 0 &&
        ::getnameinfo(reinterpret_cast<sockaddr*>(&a), len, host.data(), host.size(), serv.data(), serv.size(),
                      NI_NUMERICHOST | NI_NUMERICSERV) == 0) {
      ip = host.data();
      port = std::atoi(serv.data());
    }
  }

  int sock_;
  ConnectionTable::Conn& conn_;
  Clock::time_point deadline_ = Clock::now();
  int read_ms_, write_ms_;
  const ServiceOptions& o_;
  std::array<char, 4096> buffer_{};
  size_t begin_ = 0, end_ = 0;
  mutable bool dead_ = false;  // answered 408: what httplib writes next is dropped
};

// httplib's server with its connection loop replaced by one that keeps the connection table and
// reads each request through a DeadlineStream (the loop is httplib's own: up to keep_alive_max_count
// requests, each awaited for keep_alive_timeout).
class WatchedServer : public httplib::Server {
 public:
  WatchedServer(ConnectionTable& table, const ServiceOptions& o) : table_(table), o_(o) {}
  bool serve(socket_t sock) { return process_and_close_socket(sock); }
  void stop_serving() {
    stopped_ = true;
    stop();
  }

 private:
  bool process_and_close_socket(socket_t sock) override {
    const std::shared_ptr<ConnectionTable::Conn> c = table_.open(sock);
    current_connection = c.get();
    const int read_ms = static_cast<int>(read_timeout_sec_ * 1000 + read_timeout_usec_ / 1000);
    const int write_ms = static_cast<int>(write_timeout_sec_ * 1000 + write_timeout_usec_ / 1000);
    bool ok = false;
    DeadlineStream strm(sock, *c, read_ms, write_ms, o_);
    for (size_t count = keep_alive_max_count_; count > 0 && !stopped_; --count) {
      // The next request: its first byte within the keep-alive timeout (the first request's too),
      // then the whole of it within request_timeout_s.
      pollfd p{sock, POLLIN, 0};
      if (!strm.buffered() && (::poll(&p, 1, static_cast<int>(keep_alive_timeout_sec_ * 1000)) <= 0 || c->cut)) break;
      strm.start_request();
      bool closed = false;
      ok = process_request(strm, count == 1, closed, nullptr);
      if (!ok || closed) break;
    }
    current_connection = nullptr;
    table_.close(c);
    ::shutdown(sock, SHUT_RDWR);
    ::close(sock);
    return ok;
  }

  ConnectionTable& table_;
  const ServiceOptions& o_;
  std::atomic<bool> stopped_{false};
};

// Decoded pixels held by all requests at once, within max_pixels_in_flight; a request's share is
// given back when its answer is made.
class PixelBudget {
 public:
  explicit PixelBudget(long long limit) : limit_(limit) {}
  class Share {
   public:
    explicit Share(PixelBudget& b) : b_(b) {}
    ~Share() { b_.used_ -= held_; }
    Share(const Share&) = delete;
    Share& operator=(const Share&) = delete;
    void take(long long pixels) {
      const long long now = b_.used_ += pixels;
      held_ += pixels;
      if (now > b_.limit_)
        throw BadScoreRequest("the server is decoding " + std::to_string(now - pixels) + " pixels for other requests; " +
                                  std::to_string(pixels) + " more would pass its limit of " + std::to_string(b_.limit_) +
                                  "; retry shortly",
                              429);
    }

   private:
    PixelBudget& b_;
    long long held_ = 0;
  };

 private:
  const long long limit_;
  std::atomic<long long> used_{0};
};

}  // namespace service_detail

void check_service_options(const ServiceOptions& o) {
  auto at_least = [](const char* flag, long long value, long long min) {
    if (value < min)
      throw ConfigError(std::string(flag) + " must be at least " + std::to_string(min) + " (is " + std::to_string(value) + ")");
  };
  if (o.port < 0 || o.port > 65535) throw ConfigError("--port must be in [0, 65535] (is " + std::to_string(o.port) + ")");
  at_least("--max-body-bytes", static_cast<long long>(o.max_body_bytes), 1);
  at_least("--max-batch", o.max_batch, 1);
  at_least("--max-image-side", o.max_image_side, 1);
  if (o.max_image_side > 65535)  // the largest side PNG and JPEG headers can both state
    throw ConfigError("--max-image-side must be at most 65535 (is " + std::to_string(o.max_image_side) + ")");
  at_least("--max-json-depth", o.max_json_depth, 2);  // /score_batch's items within their body
  at_least("--max-request-pixels", o.max_request_pixels, 1);
  at_least("--max-pixels-in-flight", o.max_pixels_in_flight, o.max_request_pixels);
  at_least("--max-in-flight", o.threads, 1);
  at_least("--max-connections", o.max_connections, o.threads + 1);  // one more, to answer 429 while all score
  at_least("--max-waiting", o.max_waiting, 1);
  if (o.max_waiting >= o.max_connections)
    throw ConfigError("--max-waiting must be below --max-connections (" + std::to_string(o.max_waiting) + " >= " +
                      std::to_string(o.max_connections) + "), or slow senders can hold every connection");
  if (!(o.request_timeout_s >= 0.1 && o.request_timeout_s <= 3600))
    throw ConfigError("--request-timeout must be in [0.1, 3600] seconds (is " + number_text(o.request_timeout_s) + ")");
}

bool is_loopback_host(const std::string& host) {
  return host == "localhost" || host == "::1" || host.rfind("127.", 0) == 0;
}

struct RewardService::Impl {
  Scorer& scorer;
  std::string name;
  ServiceOptions o;
  service_detail::ConnectionTable connections;
  service_detail::WatchedServer server;
  std::mutex scorer_mutex;  // a scorer serves one thread at a time
  std::atomic<int> in_flight{0};
  service_detail::PixelBudget pixels;
  int listen_fd = -1;
  // The watchdog: trims the waiting connections every 100 ms while the service lives.
  std::mutex watch_mutex;
  std::condition_variable watch_cv;
  bool watch_stop = false;
  std::thread watchdog;
  Impl(Scorer& s, std::string n, ServiceOptions opt)
      : scorer(s), name(std::move(n)), o(std::move(opt)), connections(o), server(connections, o),
        pixels(o.max_pixels_in_flight) {}
  ~Impl() {
    {
      std::lock_guard<std::mutex> lock(watch_mutex);
      watch_stop = true;
    }
    watch_cv.notify_all();
    if (watchdog.joinable()) watchdog.join();
  }
};

RewardService::RewardService(Scorer& scorer, std::string name, ServiceOptions options)
    : impl_(std::make_unique<Impl>(scorer, std::move(name), std::move(options))) {
  Impl& im = *impl_;
  check_service_options(im.o);
  im.server.set_payload_max_length(im.o.max_body_bytes);
  // OpenCV refuses to decode images of more pixels than this (it reads the header first): a second
  // guard behind the header check.
  const std::string pixels = std::to_string(static_cast<long long>(im.o.max_image_side) * im.o.max_image_side);
  ::setenv("OPENCV_IO_MAX_IMAGE_PIXELS", pixels.c_str(), 0);
  // One thread per connection served; the connection table keeps slow senders from holding them all.
  const int threads = im.o.max_connections;
  im.server.new_task_queue = [threads] { return new httplib::ThreadPool(static_cast<size_t>(threads)); };
  // The listening socket is kept to lengthen its queue after binding (httplib listens with 5).
  im.server.set_socket_options([&im](socket_t sock) {
    int yes = 1;
    ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof(yes));
    im.listen_fd = sock;
  });
  // httplib logs a request once its answer is written: from then the connection waits for the next.
  im.server.set_logger([&im](const httplib::Request&, const httplib::Response&) {
    if (service_detail::current_connection != nullptr) im.connections.done_handling(*service_detail::current_connection);
  });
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
  // A route runs once its whole request (body included) has arrived; from then the connection table leaves
  // the connection alone. False: it was cut first, and its 408 was the answer.
  auto arrived = [&im] {
    using service_detail::current_connection;
    return current_connection == nullptr || im.connections.start_handling(*current_connection);
  };
  im.server.set_error_handler(
      httplib::Server::HandlerWithResponse([&im](const httplib::Request&, httplib::Response& res) {
        if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;  // ours, with its message
        reply(res, res.status, {{"error", status_message(res.status, im.o)}});
        return httplib::Server::HandlerResponse::Handled;
      }));
  im.server.Get("/health", [&im, arrived](const httplib::Request&, httplib::Response& res) {
    if (!arrived()) return;
    reply(res, 200, {{"status", "ok"}, {"scorer", im.name}});
  });
  im.server.Get("/describe", [&im, arrived](const httplib::Request&, httplib::Response& res) {
    if (!arrived()) return;
    reply(res, 200,
          {{"scorer", im.name},
           {"history_length", im.scorer.history_length()},
           {"history_stride_s", im.scorer.history_stride()},
           {"cameras", im.scorer.cameras()},
           {"needs_images", im.scorer.needs_images()},
           {"limits", {{"max_body_bytes", im.o.max_body_bytes}, {"max_batch", im.o.max_batch},
                       {"max_image_side", im.o.max_image_side}, {"max_json_depth", im.o.max_json_depth},
                       {"max_request_pixels", im.o.max_request_pixels},
                       {"max_pixels_in_flight", im.o.max_pixels_in_flight}, {"max_in_flight", im.o.threads},
                       {"max_connections", im.o.max_connections}, {"max_waiting", im.o.max_waiting},
                       {"request_timeout_s", im.o.request_timeout_s}}},
           {"auth", im.o.token.empty() ? "none" : "bearer"}});
  });
  auto handle = [&im, arrived](const httplib::Request& req, httplib::Response& res, bool batch) {
    if (!arrived()) return;
    struct InFlight {
      std::atomic<int>& n;
      const int now;
      explicit InFlight(std::atomic<int>& c) : n(c), now(++c) {}
      ~InFlight() { --n; }
    } guard(im.in_flight);
    auto overloaded = [&res](const std::string& why) {
      res.set_header("Retry-After", "1");
      reply(res, 429, {{"error", why}});
    };
    if (guard.now > im.o.threads)
      return overloaded("more than " + std::to_string(im.o.threads) + " requests in flight; retry shortly");
    try {
      service_detail::PixelBudget::Share share(im.pixels);
      std::vector<Item> items = parse_score_request(req.body, batch, RequestShape::of(im.scorer), im.o,
                                                    im.scorer.needs_images(), [&share](long long n) { share.take(n); });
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
    } catch (const BadScoreRequest& e) {
      if (e.status == 429) return overloaded(e.what());
      reply(res, e.status, {{"error", e.what()}});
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
  // A queue of waiting connections long enough for a flood: the kernel resets what overflows it,
  // and a client should get its 429 instead. Listening again on a listening socket only resizes it.
  if (im.listen_fd >= 0) ::listen(im.listen_fd, SOMAXCONN);
  if (!im.watchdog.joinable())
    im.watchdog = std::thread([&im] {
      std::unique_lock<std::mutex> lock(im.watch_mutex);
      while (!im.watch_cv.wait_for(lock, std::chrono::milliseconds(100), [&im] { return im.watch_stop; }))
        im.connections.cut_excess();
    });
  return port;
}

void RewardService::listen() { impl_->server.listen_after_bind(); }
void RewardService::stop() { impl_->server.stop_serving(); }
void RewardService::serve_connection(int socket) { impl_->server.serve(socket); }

}  // namespace densereward
