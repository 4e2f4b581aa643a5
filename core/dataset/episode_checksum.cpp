#include "core/dataset/episode_checksum.h"

#include "core/common/errors.h"
#include "core/dataset/hdf5_attrs.h"
#include "core/dataset/hdf5_safe_read.h"

#include <zlib.h>

#include <cstdio>
#include <nlohmann/json.hpp>
#include <vector>

namespace densereward {
namespace {

const char* const kAttributes[] = {"instruction", "failure_mode", "source", "events"};

using hdf5::read_string_attr;

// An episode's groups nest two deep (demo_N/obs/...); a damaged file can link a group into
// itself, which would recurse until the stack overflows (found by fuzz_hdf5_reader).
constexpr int kMaxDepth = 8;

void add_datasets(const H5::Group& g, const std::string& prefix, EpisodeChecksum& sum, int depth = 0) {
  if (depth > kMaxDepth)
    throw RunError("'" + prefix + "' nests groups deeper than " + std::to_string(kMaxDepth) + " (the file is damaged)");
  for (hsize_t i = 0; i < g.getNumObjs(); ++i) {
    const std::string name = g.getObjnameByIdx(i);
    if (g.getObjTypeByIdx(i) == H5G_GROUP) {
      add_datasets(g.openGroup(name), prefix + name + "/", sum, depth + 1);
      continue;
    }
    H5::DataSet d = g.openDataSet(name);
    // A virtual dataset (next_obs/) holds no data of its own: it shows frames of obs/, which are
    // checked where they are stored.
    if (d.getCreatePlist().getLayout() == H5D_VIRTUAL) continue;
    // Read in the native type of the stored one: the bytes the writer had in memory.
    const hid_t stored = H5Dget_type(d.getId());
    const hid_t native = H5Tget_native_type(stored, H5T_DIR_ASCEND);
    H5Tclose(stored);
    std::vector<unsigned char> bytes;
    try {
      bytes = read_checked(d, native, "'" + prefix + name + "'");
    } catch (...) {
      H5Tclose(native);
      throw;
    }
    H5Tclose(native);
    sum.add(prefix + name, bytes.data(), bytes.size());
  }
}

}  // namespace

void EpisodeChecksum::add(const std::string& name, const void* data, size_t bytes) { parts_[name] = crc(data, bytes); }

std::string EpisodeChecksum::parts_text() const {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  char buf[16];
  for (const auto& [name, part] : parts_) {
    std::snprintf(buf, sizeof(buf), "%08x", static_cast<unsigned>(part));
    j[name] = buf;
  }
  return j.dump();
}

EpisodeChecksum EpisodeChecksum::from_parts(const std::string& text, const std::string& where) {
  EpisodeChecksum out;
  try {
    const nlohmann::json j = nlohmann::json::parse(text);
    if (!j.is_object()) throw RunError("");
    for (const auto& [name, hex] : j.items()) {
      const std::string h = hex.get<std::string>();
      if (h.size() != 8 || h.find_first_not_of("0123456789abcdef") != std::string::npos) throw RunError("");
      out.parts_[name] = static_cast<std::uint32_t>(std::stoul(h, nullptr, 16));
    }
  } catch (const std::exception&) {
    throw RunError(where + ": its part_checksums attribute is damaged");
  }
  return out;
}

std::uint32_t EpisodeChecksum::crc(const void* data, size_t bytes) {
  uLong crc = crc32(0L, Z_NULL, 0);
  const auto* p = static_cast<const Bytef*>(data);
  while (bytes > 0) {  // crc32 takes a uInt length
    const uInt chunk = static_cast<uInt>(std::min<size_t>(bytes, 1u << 30));
    crc = crc32(crc, p, chunk);
    p += chunk;
    bytes -= chunk;
  }
  return static_cast<std::uint32_t>(crc);
}

std::string EpisodeChecksum::text() const {
  uLong crc = crc32(0L, Z_NULL, 0);
  for (const auto& [name, part] : parts_) {
    crc = crc32(crc, reinterpret_cast<const Bytef*>(name.data()), static_cast<uInt>(name.size()));
    const unsigned char b[4] = {static_cast<unsigned char>(part >> 24), static_cast<unsigned char>(part >> 16),
                                static_cast<unsigned char>(part >> 8), static_cast<unsigned char>(part)};
    crc = crc32(crc, b, 4);
  }
  char buf[16];
  std::snprintf(buf, sizeof(buf), "%08lx", crc & 0xffffffffUL);
  return std::string("crc32:") + buf;
}

std::string recompute_checksum(const H5::Group& demo) {
  EpisodeChecksum sum;
  add_datasets(demo, "", sum);
  for (const char* a : kAttributes) {
    const std::string v = read_string_attr(demo, a);
    sum.add(std::string("@") + a, v.data(), v.size());
  }
  unsigned long long seed = 0;
  demo.openAttribute("seed").read(H5::PredType::NATIVE_UINT64, &seed);
  sum.add("@seed", &seed, sizeof(seed));
  return sum.text();
}

}  // namespace densereward
