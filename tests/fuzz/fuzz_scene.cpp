// The scene's object library (YAML: objects, containers, their parts and meshes) on arbitrary
// text: a ConfigError naming the file and key, or a library; never a crash or another exception.
#include <cstddef>
#include <cstdint>

#include "core/common/errors.h"
#include "core/scene/object_library.h"
#include "fuzz_util.h"

using namespace densereward;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  static const bool meshes = [] {  // the library's mesh paths resolve to the real meshes
    std::error_code ec;
    std::filesystem::create_directory_symlink(DENSEREWARD_FUZZ_CONFIG_DIR "/objects/meshes", fuzz::scratch() / "meshes", ec);
    return true;
  }();
  (void)meshes;
  const std::string path = fuzz::write_input("library.yaml", data, size);
  try {
    (void)ObjectLibrary::load(path);
  } catch (const ConfigError&) {
  }
  return 0;
}
