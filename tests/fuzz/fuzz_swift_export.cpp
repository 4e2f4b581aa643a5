// The ms-swift exporter's input: an arbitrary shard file read and exported (every 25th frame);
// every line written must be JSON that names only images that exist. And json_text on the raw
// bytes: what it writes always parses, back to the same text whenever the text is valid UTF-8.
#include <H5Cpp.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "core/common/errors.h"
#include "core/common/json.h"
#include "core/dataset/hdf5_reader.h"
#include "core/dataset/swift_export.h"
#include "fuzz_util.h"

using namespace densereward;
namespace fs = std::filesystem;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  {
    // Any bytes as a JSON string: the text is always valid JSON, and valid UTF-8 round-trips.
    const nlohmann::json parsed = nlohmann::json::parse(json_text(Json(text)));
    bool valid_utf8 = true;
    try {
      (void)nlohmann::json(text).dump();
    } catch (const nlohmann::json::type_error&) {
      valid_utf8 = false;
    }
    if (!parsed.is_string() || (valid_utf8 && parsed.get<std::string>() != text)) std::abort();
  }
  const fs::path dir = fuzz::scratch() / "dataset", out = fuzz::scratch() / "swift";
  fs::create_directories(dir);
  fuzz::write_input("dataset/data_000.hdf5", data, size);
  std::error_code ec;
  fs::remove_all(out, ec);
  fs::create_directories(out);
  try {
    DatasetReader reader(dir.string());
    SwiftOptions o;
    o.every = 25;
    o.prompt_file = DENSEREWARD_FUZZ_CONFIG_DIR "/prompts/reward_prompt.txt";
    export_swift(reader, o, (out / "train.jsonl").string());
    std::ifstream in(out / "train.jsonl");
    for (std::string line; std::getline(in, line);) {
      const nlohmann::json j = nlohmann::json::parse(line);  // throws (a finding) when invalid
      for (const auto& image : j.at("images"))
        if (!fs::exists(image.get<std::string>())) std::abort();
    }
  } catch (const ConfigError&) {
  } catch (const RunError&) {
  }
  H5garbage_collect();  // HDF5's free lists, so that one run's memory does not carry into the next
  return 0;
}
