// The mesh loader (assimp, then the merge into one triangle mesh) on arbitrary bytes; the first
// byte picks the file extension, and with it assimp's importer. A ConfigError naming the file,
// or a mesh with finite vertices and in-range indices; never a crash.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "core/common/errors.h"
#include "core/robot/mesh_loader.h"
#include "fuzz_util.h"

using namespace densereward;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  if (size < 1) return 0;
  static const char* kExtensions[] = {".obj", ".stl", ".ply", ".dae", ".off"};
  const std::string name = std::string("mesh") + kExtensions[data[0] % 5];
  const std::string path = fuzz::write_input(name, data + 1, size - 1);
  try {
    const auto mesh = load_mesh(path, Vec3(1, 1, 1), "fuzz");
    for (const auto& v : mesh->vertices)
      if (!v.allFinite()) std::abort();  // would poison collision checking and rendering
    for (const auto& t : mesh->faces)
      for (int k = 0; k < 3; ++k)
        if (t[k] < 0 || static_cast<size_t>(t[k]) >= mesh->vertices.size()) std::abort();
  } catch (const ConfigError&) {
  }
  return 0;
}
