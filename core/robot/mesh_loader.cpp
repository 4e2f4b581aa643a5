#include "core/robot/mesh_loader.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <assimp/Importer.hpp>
#include <algorithm>
#include <filesystem>
#include <map>
#include <mutex>

#include "core/common/errors.h"

namespace densereward {

bool turn_faces_outward(TriangleMesh& mesh) {
  // Written here rather than assimp's FixInfacingNormals: that step judges by the stored normals
  // with a bounding-box heuristic (it skips meshes without normals and can miss concave ones),
  // while the winding is what the engines and the grasp sampler read. For a closed mesh the sign
  // of the enclosed volume says it exactly: sum over faces of v0 . (v1 x v2) / 6. An open mesh
  // encloses nothing, so its winding is left as it is.
  std::map<std::pair<int, int>, int> edges;
  for (const Eigen::Vector3i& f : mesh.faces)
    for (int k = 0; k < 3; ++k) ++edges[std::minmax(f[k], f[(k + 1) % 3])];
  for (const auto& [edge, n] : edges)
    if (n != 2) return false;
  double volume = 0;
  for (const Eigen::Vector3i& f : mesh.faces) {
    const Eigen::Vector3d a = mesh.vertices[static_cast<size_t>(f[0])].cast<double>();
    const Eigen::Vector3d b = mesh.vertices[static_cast<size_t>(f[1])].cast<double>();
    const Eigen::Vector3d c = mesh.vertices[static_cast<size_t>(f[2])].cast<double>();
    volume += a.dot(b.cross(c)) / 6.0;
  }
  if (volume >= 0) return false;
  for (Eigen::Vector3i& f : mesh.faces) std::swap(f[1], f[2]);
  return true;
}

std::shared_ptr<const TriangleMesh> load_mesh(const std::string& path, const Vec3& scale,
                                              const std::string& context) {
  const std::string where = context.empty() ? "" : " (" + context + ")";
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw ConfigError("mesh file '" + path + "'" + where + " does not exist");

  // Meshes are read once per process and shared: scenes reuse the same object files.
  static std::mutex mutex;
  static std::map<std::string, std::shared_ptr<const TriangleMesh>> cache;
  const std::string key = path + "|" + std::to_string(scale.x()) + "," +
                          std::to_string(scale.y()) + "," + std::to_string(scale.z());
  {
    std::lock_guard<std::mutex> lock(mutex);
    if (auto it = cache.find(key); it != cache.end()) return it->second;
  }

  Assimp::Importer importer;
  // FindDegenerates turns zero-area triangles into lines and points, which SortByPType sets apart.
  const aiScene* scene = importer.ReadFile(
      path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_PreTransformVertices |
                aiProcess_FindDegenerates | aiProcess_SortByPType);
  if (scene == nullptr)
    throw ConfigError("mesh file '" + path + "'" + where +
                      " cannot be read: " + importer.GetErrorString());
  auto mesh = std::make_shared<TriangleMesh>();
  mesh->source = path;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* am = scene->mMeshes[m];
    if (!(am->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;
    const int base = static_cast<int>(mesh->vertices.size());
    for (unsigned v = 0; v < am->mNumVertices; ++v)
      mesh->vertices.emplace_back(static_cast<float>(am->mVertices[v].x * scale.x()),
                                  static_cast<float>(am->mVertices[v].y * scale.y()),
                                  static_cast<float>(am->mVertices[v].z * scale.z()));
    for (unsigned f = 0; f < am->mNumFaces; ++f) {
      const aiFace& face = am->mFaces[f];
      if (face.mNumIndices != 3) continue;
      mesh->faces.emplace_back(base + static_cast<int>(face.mIndices[0]),
                               base + static_cast<int>(face.mIndices[1]),
                               base + static_cast<int>(face.mIndices[2]));
    }
  }
  if (mesh->faces.empty())
    throw ConfigError("mesh file '" + path + "'" + where + " contains no triangles");
  turn_faces_outward(*mesh);
  std::lock_guard<std::mutex> lock(mutex);
  cache[key] = mesh;
  return mesh;
}

}  // namespace densereward
