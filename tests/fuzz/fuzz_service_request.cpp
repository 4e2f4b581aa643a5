// The reward service's request parser on arbitrary bodies (the first byte picks /score or
// /score_batch): a BadScoreRequest (HTTP 400) or items within the limits; never a crash.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "core/service/reward_service.h"

using namespace densereward;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  if (size < 1) return 0;
  ServiceOptions o;
  o.max_batch = 8;
  o.max_image_side = 64;
  const bool batch = data[0] & 1;
  const std::string body(reinterpret_cast<const char*>(data + 1), size - 1);
  try {
    const std::vector<ScoreRequestItem> items = parse_score_request(body, batch, RequestShape{2, 0.2, {"exterior", "wrist"}}, o);
    // One item for /score; 0..max_batch for /score_batch (an empty batch gets empty answers).
    if ((!batch && items.size() != 1) || items.size() > static_cast<size_t>(o.max_batch)) std::abort();
    for (const ScoreRequestItem& it : items) {
      if (it.input.history.size() != 2 || it.frames.empty()) std::abort();
      for (const Image& im : it.frames)
        if (im.width > o.max_image_side || im.height > o.max_image_side) std::abort();
    }
  } catch (const BadScoreRequest&) {
  }
  return 0;
}
