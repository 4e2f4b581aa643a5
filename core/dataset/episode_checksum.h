// The checksum each episode carries (attribute "checksum" of data/demo_N): CRC-32 (zlib) of every
// array of the episode as written, and of its instruction, mode, source, seed and events, each
// part named, combined in name order. `densereward verify` recomputes it from the file.
#pragma once

#include <H5Cpp.h>

#include <cstdint>
#include <map>
#include <string>

namespace densereward {

class EpisodeChecksum {
 public:
  void add(const std::string& name, const void* data, size_t bytes);
  [[nodiscard]] std::string text() const;  // "crc32:" + 8 hex digits

 private:
  std::map<std::string, std::uint32_t> parts_;
};

// Recomputes the checksum of an episode group from the file (throws H5::Exception when a part
// cannot be read, e.g. a corrupt compressed chunk).
std::string recompute_checksum(const H5::Group& demo);

}  // namespace densereward
