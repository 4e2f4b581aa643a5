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
  // Each part's CRC (attribute "part_checksums", JSON {name: 8 hex digits}), so that a reader can
  // check the arrays it reads without reading the rest; they combine to text().
  [[nodiscard]] std::string parts_text() const;
  // The parts of a stored parts_text(); throws RunError naming `where` when it is not one.
  static EpisodeChecksum from_parts(const std::string& parts_text, const std::string& where);
  [[nodiscard]] const std::map<std::string, std::uint32_t>& parts() const { return parts_; }
  static std::uint32_t crc(const void* data, size_t bytes);

 private:
  std::map<std::string, std::uint32_t> parts_;
};

// Recomputes the checksum of an episode group from the file (throws H5::Exception when a part
// cannot be read, e.g. a corrupt compressed chunk).
std::string recompute_checksum(const H5::Group& demo);

}  // namespace densereward
