#include "core/robot/mesh_loader.h"

#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <assimp/Importer.hpp>
#include <algorithm>
#include <cctype>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <set>

#include "core/common/errors.h"

namespace densereward {

FaceOrientation orient_faces(TriangleMesh& mesh) {
  // Written here: assimp's FixInfacingNormals judges by the stored normals with a bounding-box
  // heuristic (it skips meshes without normals and misses concave and mixed ones), and no step of
  // it makes the winding consistent, which is what the engines and the grasp sampler read (MuJoCo
  // refuses a mesh whose faces disagree: "faces have inconsistent orientation").
  FaceOrientation out;
  const auto edge = [](int a, int b) { return std::pair<int, int>(std::min(a, b), std::max(a, b)); };
  std::map<std::pair<int, int>, std::vector<int>> faces_of;  // undirected edge -> faces
  for (size_t i = 0; i < mesh.faces.size(); ++i)
    for (int k = 0; k < 3; ++k) faces_of[edge(mesh.faces[i][k], mesh.faces[i][(k + 1) % 3])].push_back(static_cast<int>(i));
  const auto has_directed = [&](const Eigen::Vector3i& f, int a, int b) {
    for (int k = 0; k < 3; ++k)
      if (f[k] == a && f[(k + 1) % 3] == b) return true;
    return false;
  };
  // 1. Across each edge of exactly two faces, the second face runs the edge the other way (a
  //    breadth-first walk from the first face of each connected part).
  std::vector<int> part(mesh.faces.size(), -1);
  std::vector<bool> closed;
  for (size_t seed = 0; seed < mesh.faces.size(); ++seed) {
    if (part[seed] >= 0) continue;
    const int id = static_cast<int>(closed.size());
    closed.push_back(true);
    std::deque<int> queue{static_cast<int>(seed)};
    part[seed] = id;
    while (!queue.empty()) {
      const int f = queue.front();
      queue.pop_front();
      for (int k = 0; k < 3; ++k) {
        const int a = mesh.faces[static_cast<size_t>(f)][k], b = mesh.faces[static_cast<size_t>(f)][(k + 1) % 3];
        const std::vector<int>& around = faces_of[edge(a, b)];
        if (around.size() != 2) {
          closed[static_cast<size_t>(id)] = false;  // a border or a non-manifold edge
          continue;
        }
        const int g = around[0] == f ? around[1] : around[0];
        if (part[static_cast<size_t>(g)] >= 0) continue;
        part[static_cast<size_t>(g)] = id;
        Eigen::Vector3i& other = mesh.faces[static_cast<size_t>(g)];
        if (has_directed(other, a, b)) {
          std::swap(other[1], other[2]);
          ++out.turned;
        }
        queue.push_back(g);
      }
    }
  }
  // 2. A closed part encloses a volume: sum over its faces of v0 . (v1 x v2) / 6, negative when
  //    it is wound inwards. An open part encloses nothing, so its winding is left as it is.
  std::vector<double> volume(closed.size(), 0.0);
  for (size_t i = 0; i < mesh.faces.size(); ++i) {
    const Eigen::Vector3i& f = mesh.faces[i];
    const Eigen::Vector3d a = mesh.vertices[static_cast<size_t>(f[0])].cast<double>();
    const Eigen::Vector3d b = mesh.vertices[static_cast<size_t>(f[1])].cast<double>();
    const Eigen::Vector3d c = mesh.vertices[static_cast<size_t>(f[2])].cast<double>();
    volume[static_cast<size_t>(part[i])] += a.dot(b.cross(c)) / 6.0;
  }
  for (size_t i = 0; i < mesh.faces.size(); ++i) {
    const auto p = static_cast<size_t>(part[i]);
    if (closed[p] && volume[p] < 0) {
      std::swap(mesh.faces[i][1], mesh.faces[i][2]);
      ++out.turned;
    }
  }
  // 3. Where three or more faces meet at an edge no winding agrees; the faces that would run an
  //    edge a second time the same way are dropped.
  std::set<std::pair<int, int>> directed;
  std::vector<Eigen::Vector3i> kept;
  for (const Eigen::Vector3i& f : mesh.faces) {
    bool repeats = false;
    for (int k = 0; k < 3; ++k) repeats = repeats || directed.count({f[k], f[(k + 1) % 3]}) > 0;
    if (repeats) {
      ++out.dropped;
      continue;
    }
    for (int k = 0; k < 3; ++k) directed.insert({f[k], f[(k + 1) % 3]});
    kept.push_back(f);
  }
  mesh.faces = std::move(kept);
  return out;
}

bool declared_y_up(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == ".gltf" || ext == ".glb") return true;  // Y-up by the glTF specification
  if (ext != ".dae") return false;
  std::ifstream in(path);
  std::string head(8192, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<size_t>(in.gcount()));
  return head.find("<up_axis>Y_UP</up_axis>") != std::string::npos;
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
  // A Collada file's vertices as written: assimp would otherwise rotate a Z_UP file (as ROS robot
  // meshes declare) to Y-up, which URDF frames do not expect (RViz and MoveIt ignore the tag too).
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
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
  (void)orient_faces(*mesh);
  std::lock_guard<std::mutex> lock(mutex);
  cache[key] = mesh;
  return mesh;
}

}  // namespace densereward
