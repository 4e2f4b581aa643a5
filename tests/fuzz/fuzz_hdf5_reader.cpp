// The dataset reader and `verify` on an arbitrary shard file: a ConfigError or RunError naming
// the file, or episodes whose arrays have the lengths they claim; never a crash.
#include <H5Cpp.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>

#include "core/common/errors.h"
#include "core/dataset/dataset_verify.h"
#include "core/dataset/hdf5_reader.h"
#include "fuzz_util.h"

using namespace densereward;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  const std::filesystem::path dir = fuzz::scratch() / "dataset";
  std::filesystem::create_directories(dir);
  fuzz::write_input("dataset/data_000.hdf5", data, size);
  try {
    DatasetReader reader(dir.string());
    for (const EpisodeSummary& e : reader.episodes()) {
      const size_t n = static_cast<size_t>(e.frames);
      if (e.rewards.size() != n || e.progress.size() != n || e.phases.size() != n) std::abort();
      for (const std::string& camera : e.cameras) {
        const std::vector<Image> frames = reader.images(e, camera);
        for (const Image& im : frames)
          if (im.pixels.size() != static_cast<size_t>(im.width) * static_cast<size_t>(im.height) * 3) std::abort();
      }
    }
  } catch (const ConfigError&) {
  } catch (const RunError&) {
  }
  try {
    (void)verify_dataset(dir.string(), false);
  } catch (const ConfigError&) {
  } catch (const RunError&) {
  }
  H5garbage_collect();  // HDF5's free lists, so that one run's memory does not carry into the next
  return 0;
}
