#include "mjcf_builder.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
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

std::string MaterialAssets::image_texture(const std::shared_ptr<const Image>& image, bool cube) {
  for (const ImageTexture& t : images_)
    if (t.image == image && t.cube == cube) return t.name;
  ImageTexture t{"tex" + std::to_string(textures_++), image, cube, std::min(image->width, image->height)};
  if (cube)
    assets_ << "<texture name=\"" << t.name << "\" type=\"cube\" builtin=\"flat\" width=\"" << t.size
            << "\" height=\"" << t.size << "\" rgb1=\"1 1 1\"/>\n";
  else
    assets_ << "<texture name=\"" << t.name << "\" type=\"2d\" builtin=\"flat\" width=\"" << image->width
            << "\" height=\"" << image->height << "\" rgb1=\"1 1 1\"/>\n";
  images_.push_back(t);
  return t.name;
}

std::string MaterialAssets::add(const Material& mat, Geometry::Type type) {
  const bool cube = type != Geometry::Type::kBox && type != Geometry::Type::kPlane;
  const Texture& tx = mat.texture;
  auto rgb = [](const Eigen::Vector3f& c) {
    return number_text(c.x()) + " " + number_text(c.y()) + " " + number_text(c.z());
  };
  std::string texture;
  if (tx.kind == Texture::Kind::kImage) {
    if (!tx.image || tx.image->channels != 3 || tx.image->width < 1 || tx.image->height < 1 ||
        tx.image->pixels.size() != static_cast<size_t>(tx.image->width) * tx.image->height * 3)
      throw std::runtime_error("texture '" + tx.name + "' has no RGB image");
    texture = image_texture(tx.image, cube);
  } else if (tx.kind != Texture::Kind::kNone) {
    texture = "tex" + std::to_string(textures_++);
    assets_ << "<texture name=\"" << texture << "\" type=\"" << (cube ? "cube" : "2d") << "\" width=\"128\" height=\"128\" ";
    if (tx.kind == Texture::Kind::kChecker)
      assets_ << "builtin=\"checker\" rgb1=\"" << rgb(tx.rgb1) << "\" rgb2=\"" << rgb(tx.rgb2) << "\"";
    else if (tx.kind == Texture::Kind::kGradient)
      assets_ << "builtin=\"gradient\" rgb1=\"" << rgb(tx.rgb1) << "\" rgb2=\"" << rgb(tx.rgb2) << "\"";
    else
      assets_ << "builtin=\"flat\" rgb1=\"" << rgb(tx.rgb1) << "\" mark=\"random\" random=\"" << number_text(tx.noise)
              << "\" markrgb=\"" << rgb(tx.rgb2) << "\"";
    assets_ << "/>\n";
  }
  const std::string name = "mat" + std::to_string(materials_++);
  assets_ << "<material name=\"" << name << "\" specular=\"" << number_text(mat.specular) << "\" shininess=\""
          << number_text(mat.shininess) << "\" reflectance=\"" << number_text(mat.reflectance) << "\"";
  if (!texture.empty())
    assets_ << " texture=\"" << texture << "\" texuniform=\"true\" texrepeat=\"" << number_text(tx.repeat) << " "
            << number_text(tx.repeat) << "\"";
  assets_ << "/>\n";
  return name;
}

void MaterialAssets::fill_images(mjModel* m) const {
  for (const ImageTexture& t : images_) {
    const int id = mj_name2id(m, mjOBJ_TEXTURE, t.name.c_str());
    if (id < 0) throw std::runtime_error("texture '" + t.name + "' missing from the compiled model");
    mjtByte* out = m->tex_rgb + m->tex_adr[id];
    const Image& im = *t.image;
    const int want_w = t.cube ? t.size : im.width, want_h = t.cube ? 6 * t.size : im.height;
    if (m->tex_width[id] != want_w || m->tex_height[id] != want_h)
      throw std::runtime_error("texture '" + t.name + "' compiled as " + std::to_string(m->tex_width[id]) + " x " +
                               std::to_string(m->tex_height[id]) + " texels, not " + std::to_string(want_w) + " x " +
                               std::to_string(want_h));
    if (!t.cube) {
      // OpenGL's first texel row is the bottom of the image.
      const size_t row = static_cast<size_t>(im.width) * 3;
      for (int y = 0; y < im.height; ++y)
        std::memcpy(out + static_cast<size_t>(y) * row, im.pixels.data() + static_cast<size_t>(im.height - 1 - y) * row, row);
      continue;
    }
    // Every face of the cube: the image's central square, the same on all six.
    const int n = t.size, x0 = (im.width - n) / 2, y0 = (im.height - n) / 2;
    for (int face = 0; face < 6; ++face)
      for (int y = 0; y < n; ++y)
        std::memcpy(out + (static_cast<size_t>(face) * n + y) * n * 3,
                    im.pixels.data() + (static_cast<size_t>(y0 + y) * im.width + x0) * 3, static_cast<size_t>(n) * 3);
  }
}

std::string geom_xml(const Geometry& g, const std::string& name, const std::string& extra,
                     MeshAssets& assets, MaterialAssets* materials) {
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
  if (materials != nullptr && !g.material.is_default()) os << " material=\"" << materials->add(g.material, g.type) << "\"";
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
