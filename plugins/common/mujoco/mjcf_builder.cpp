#include "mjcf_builder.h"

#include <Eigen/Eigenvalues>
#include <cstdio>
#include <cstring>
#include <memory>
#include <mutex>
#include <stdexcept>
#include "densereward/number_text.h"

namespace densereward::mjcf {
namespace {

thread_local std::string g_last_warning;

void on_error(const char* msg) { throw std::runtime_error(std::string("MuJoCo error: ") + msg); }
void on_warning(const char* msg) { g_last_warning = msg; }

}  // namespace

std::string vec_text(const Vec3& v) { return number_text(v.x()) + " " + number_text(v.y()) + " " + number_text(v.z()); }

std::string pose_attrs(const Pose& p) {
  const Quat q(p.linear());
  return "pos=\"" + vec_text(p.translation()) + "\" quat=\"" + number_text(q.w()) + " " + number_text(q.x()) +
         " " + number_text(q.y()) + " " + number_text(q.z()) + "\"";
}

std::string rgba_text(const Eigen::Vector4f& c) {
  return number_text(c[0]) + " " + number_text(c[1]) + " " + number_text(c[2]) + " " + number_text(c[3]);
}

std::string MeshAssets::add(const TriangleMesh& mesh) {
  for (size_t i = 0; i < meshes_.size(); ++i)
    if (meshes_[i] == &mesh) return "mesh" + std::to_string(i);
  const std::string name = "mesh" + std::to_string(meshes_.size());
  meshes_.push_back(&mesh);
  assets_ << "<mesh name=\"" << name << "\" vertex=\"";
  for (const auto& v : mesh.vertices) assets_ << number_text(v.x()) << ' ' << number_text(v.y()) << ' ' << number_text(v.z()) << ' ';
  assets_ << "\" face=\"";
  for (const auto& f : mesh.faces) assets_ << f.x() << ' ' << f.y() << ' ' << f.z() << ' ';
  assets_ << "\"/>\n";
  return name;
}

std::string geom_xml(const Geometry& g, const std::string& name, const std::string& extra,
                     MeshAssets& assets) {
  std::ostringstream os;
  os << "<geom";
  if (!name.empty()) os << " name=\"" << name << "\"";
  switch (g.type) {
    case Geometry::Type::kBox:
      os << " type=\"box\" size=\"" << vec_text(g.size / 2) << "\"";
      break;
    case Geometry::Type::kSphere:
      os << " type=\"sphere\" size=\"" << number_text(g.size.x()) << "\"";
      break;
    case Geometry::Type::kCylinder:
      os << " type=\"cylinder\" size=\"" << number_text(g.size.x()) << " " << number_text(g.size.y() / 2) << "\"";
      break;
    case Geometry::Type::kCapsule:
      os << " type=\"capsule\" size=\"" << number_text(g.size.x()) << " " << number_text(g.size.y() / 2) << "\"";
      break;
    case Geometry::Type::kMesh:
      os << " type=\"mesh\" mesh=\"" << assets.add(*g.mesh) << "\"";
      break;
    case Geometry::Type::kPlane:
      os << " type=\"plane\" size=\"5 5 0.1\"";
      break;
  }
  os << " " << pose_attrs(g.origin) << " rgba=\"" << rgba_text(g.rgba) << "\" " << extra << "/>";
  return os.str();
}

std::string inertial_xml(const Inertial& in) {
  if (in.mass <= 0) return "";
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(in.inertia);
  Eigen::Vector3d d = es.eigenvalues().cwiseMax(1e-8);
  Eigen::Matrix3d R = es.eigenvectors();
  if (R.determinant() < 0) R.col(2) *= -1;
  // MuJoCo requires A + B >= C for the principal moments; measured tensors sometimes miss by a
  // rounding error.
  for (int i = 0; i < 3; ++i) {
    const double others = d.sum() - d[i];
    if (others < d[i]) d[(i + 1) % 3] += d[i] - others;
  }
  Pose frame = Pose::Identity();
  frame.linear() = R;
  frame.translation() = in.com;
  return "<inertial " + pose_attrs(frame) + " mass=\"" + number_text(in.mass) + "\" diaginertia=\"" +
         vec_text(d) + "\"/>";
}

Result<mjModel*> compile(const std::string& xml) {
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const char* name = "densereward_model.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), name, static_cast<int>(xml.size())) != 0)
    return Status::error("cannot make a MuJoCo virtual file for the model");
  const int idx = mj_findFileVFS(vfs.get(), name);
  std::memcpy(vfs->filedata[idx], xml.data(), xml.size());
  char error[1024] = {0};
  mjModel* m = nullptr;
  try {
    m = mj_loadXML(name, vfs.get(), error, sizeof(error));
  } catch (const std::exception& e) {
    mj_deleteVFS(vfs.get());
    return Status::error(e.what());
  }
  mj_deleteVFS(vfs.get());
  if (m == nullptr) return Status::error(std::string("MuJoCo could not compile the scene: ") + error);
  return m;
}

void install_error_handlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    mju_user_error = on_error;
    mju_user_warning = on_warning;
  });
}

std::string last_warning() { return g_last_warning; }

}  // namespace densereward::mjcf
