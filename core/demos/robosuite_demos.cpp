#include "core/demos/robosuite_demos.h"

#include <H5Cpp.h>
#include <mujoco/mujoco.h>
#include <tinyxml2.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <mutex>

#include "core/common/errors.h"
#include "core/dataset/hdf5_attrs.h"
#include "core/dataset/hdf5_safe_read.h"
#include "core/robot/mjcf_robot.h"

namespace fs = std::filesystem;

namespace densereward {
namespace {

// demo_N sorted by N (h5py lists demo_10 before demo_2).
int demo_number(const std::string& name) {
  if (name.rfind("demo_", 0) != 0 || name.size() == 5) return -1;
  for (size_t i = 5; i < name.size(); ++i)
    if (name[i] < '0' || name[i] > '9') return -1;
  return std::stoi(name.substr(5));
}

Eigen::MatrixXd read_matrix(const H5::Group& g, const std::string& name, const std::string& where) {
  if (!g.nameExists(name)) throw ConfigError(where + " has no '" + name + "' dataset");
  const H5::DataSet d = g.openDataSet(name);
  const H5::DataSpace space = d.getSpace();
  if (space.getSimpleExtentNdims() != 2) throw ConfigError(where + "/" + name + " is not a 2-D array");
  hsize_t dims[2];
  space.getSimpleExtentDims(dims);
  (void)checked_elements(d, sizeof(double), where + "/" + name);
  std::vector<double> buffer(static_cast<size_t>(dims[0] * dims[1]));
  d.read(buffer.data(), H5::PredType::NATIVE_DOUBLE);
  Eigen::MatrixXd out = Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      buffer.data(), static_cast<Eigen::Index>(dims[0]), static_cast<Eigen::Index>(dims[1]));
  if (!out.allFinite()) throw ConfigError(where + "/" + name + " holds values that are not finite");
  return out;
}

// The MJCF text parsed: ConfigError naming `what` and the line where it does not parse.
void parse_mjcf(tinyxml2::XMLDocument& doc, const std::string& xml, const std::string& what) {
  if (doc.Parse(xml.c_str(), xml.size()) != tinyxml2::XML_SUCCESS)
    throw ConfigError(what + ": the model's MJCF does not parse (line " + std::to_string(doc.ErrorLineNum()) +
                      "): " + doc.ErrorStr());
}

// Every element of the document, depth first, given to `visit` (which may edit its attributes).
template <class Visit>
void each_element(tinyxml2::XMLDocument& doc, Visit visit) {
  std::vector<tinyxml2::XMLElement*> stack{doc.RootElement()};
  while (!stack.empty()) {
    tinyxml2::XMLElement* e = stack.back();
    stack.pop_back();
    if (e == nullptr) continue;
    for (tinyxml2::XMLElement* c = e->FirstChildElement(); c != nullptr; c = c->NextSiblingElement()) stack.push_back(c);
    visit(e);
  }
}

std::string mjcf_text(const tinyxml2::XMLDocument& doc) {
  tinyxml2::XMLPrinter printer;
  doc.Print(&printer);
  return printer.CStr();
}

Pose pose_from_matrix(const mjtNum* pos, const mjtNum* mat) {
  Pose p = Pose::Identity();
  p.linear() << mat[0], mat[1], mat[2], mat[3], mat[4], mat[5], mat[6], mat[7], mat[8];
  p.translation() = Vec3(pos[0], pos[1], pos[2]);
  return p;
}

}  // namespace

RobosuiteDemoFile::RobosuiteDemoFile(std::string path) : path_(std::move(path)) {
  try {
    H5::Exception::dontPrint();
    if (!fs::is_regular_file(path_)) throw ConfigError("demonstration file '" + path_ + "' does not exist");
    const H5::H5File f(path_, H5F_ACC_RDONLY);
    if (!f.nameExists("data")) throw ConfigError("demonstration file '" + path_ + "' has no 'data' group (robosuite's layout)");
    const H5::Group data = f.openGroup("data");
    env_ = hdf5::read_string_attr(data, "env");
    if (data.attrExists("env_info")) env_info_ = hdf5::read_string_attr(data, "env_info");
    for (hsize_t i = 0; i < data.getNumObjs(); ++i) {
      const std::string name = data.getObjnameByIdx(i);
      if (demo_number(name) >= 0) demos_.push_back(name);
    }
    std::sort(demos_.begin(), demos_.end(),
              [](const std::string& a, const std::string& b) { return demo_number(a) < demo_number(b); });
    if (demos_.empty()) throw ConfigError("demonstration file '" + path_ + "' has no demo_N group under 'data'");
  } catch (const H5::Exception& e) {
    throw ConfigError("demonstration file '" + path_ + "' cannot be read: " + hdf5_failure(e));
  }
}

RobosuiteDemo RobosuiteDemoFile::read(const std::string& demo) const {
  const std::string where = "'" + path_ + "' data/" + demo;
  try {
    const H5::H5File f(path_, H5F_ACC_RDONLY);
    const H5::Group g = f.openGroup("data/" + demo);
    RobosuiteDemo out;
    out.name = demo;
    if (!g.attrExists("model_file"))
      throw ConfigError(where + " has no model_file attribute (the MJCF it was recorded in): it cannot be replayed");
    out.model_xml = hdf5::read_string_attr(g, "model_file");
    out.states = read_matrix(g, "states", where);
    out.actions = read_matrix(g, "actions", where);
    if (out.states.rows() != out.actions.rows())
      throw ConfigError(where + ": " + std::to_string(out.states.rows()) + " states but " +
                        std::to_string(out.actions.rows()) + " actions (robosuite records one state per action)");
    if (out.states.rows() == 0) throw ConfigError(where + " has no states");
    return out;
  } catch (const H5::Exception& e) {
    throw ConfigError(where + " cannot be read: " + hdf5_failure(e));
  }
}

Mujoco22Mjcf mjcf_for_mujoco22(const std::string& xml, const std::vector<std::string>& asset_dirs,
                               const std::string& what) {
  tinyxml2::XMLDocument doc;
  parse_mjcf(doc, xml, what);
  Mujoco22Mjcf out;
  auto label = [](const tinyxml2::XMLElement* e) {
    const char* name = e->Attribute("name");
    return std::string(e->Name()) + (name != nullptr ? " '" + std::string(name) + "'" : "") + " (line " +
           std::to_string(e->GetLineNum()) + ")";
  };
  each_element(doc, [&](tinyxml2::XMLElement* e) {
    const std::string tag = e->Name();
    // MuJoCo 3 attributes with a 2.2 equivalent (docs/robots-scenes-cameras.md's table).
    if (tag == "texture" && e->Attribute("colorspace") != nullptr) {
      e->DeleteAttribute("colorspace");  // 2.2 reads every texture as sRGB
      out.changes.push_back(label(e) + ": colorspace dropped");
    }
    if (tag == "light" && e->Attribute("type") != nullptr) {
      const std::string type = e->Attribute("type");
      if (type != "directional" && type != "spot")
        throw ConfigError(what + ": " + label(e) + " has type=\"" + type + "\", a light MuJoCo 2.2 cannot make");
      e->DeleteAttribute("type");
      if (type == "directional") e->SetAttribute("directional", "true");
      out.changes.push_back(label(e) + ": type=\"" + type + "\" as directional=\"" +
                            (type == "directional" ? "true" : "false") + "\"");
    }
    if (tag == "mesh" && e->Attribute("content_type") != nullptr) {
      // 2.2 tells a mesh's format by its file name's ending; MuJoCo 3 may name it instead.
      const std::string type = e->Attribute("content_type");
      const char* file = e->Attribute("file");
      const std::string ending = file != nullptr ? fs::path(file).extension().string() : "";
      const bool agrees = (type == "model/stl" && (ending == ".stl" || ending == ".STL")) ||
                          (type == "model/obj" && (ending == ".obj" || ending == ".OBJ")) ||
                          (type == "model/vnd.mujoco.msh" && ending == ".msh");
      if (!agrees)
        throw ConfigError(what + ": " + label(e) + " has content_type=\"" + type +
                          "\", which MuJoCo 2.2 cannot read from a file ending '" + ending + "'");
      e->DeleteAttribute("content_type");
      out.changes.push_back(label(e) + ": content_type dropped (the file's ending says it)");
    }
    // Asset paths of the recording machine, found again here.
    if (const char* file = e->Attribute("file"); file != nullptr) {
      const std::string path = file;
      std::error_code ec;
      if (fs::is_regular_file(path, ec)) return;
      std::string found;
      const std::string marker = "robosuite/models/assets/";
      if (const size_t at = path.rfind(marker); at != std::string::npos)
        for (const std::string& dir : asset_dirs) {
          const fs::path candidate = fs::path(dir) / path.substr(at + marker.size());
          if (fs::is_regular_file(candidate, ec)) {
            found = candidate.string();
            break;
          }
        }
      if (found.empty())
        throw ConfigError(what + ": " + label(e) + " names '" + path + "', which is not here" +
                          (asset_dirs.empty() ? std::string(" (give robosuite's models/assets folder with --assets)")
                                              : " nor under " + asset_dirs.front()));
      e->SetAttribute("file", found.c_str());
    }
  });
  out.xml = mjcf_text(doc);
  return out;
}

std::string mjcf_without_textures(const std::string& xml, const std::string& what) {
  tinyxml2::XMLDocument doc;
  parse_mjcf(doc, xml, what);
  std::vector<tinyxml2::XMLElement*> textures;
  each_element(doc, [&](tinyxml2::XMLElement* e) {
    const std::string tag = e->Name();
    if (tag == "texture") textures.push_back(e);
    if (tag == "material") e->DeleteAttribute("texture");
  });
  for (tinyxml2::XMLElement* t : textures) t->Parent()->DeleteChild(t);
  return mjcf_text(doc);
}

namespace {

// `xml` compiled by MuJoCo 2.2, through its virtual file system (the asset paths are absolute).
mjModel* compile_demo_model(const std::string& xml, const std::string& what) {
  static std::mutex mutex;  // MuJoCo 2.2's XML reader keeps process-wide state
  std::lock_guard<std::mutex> lock(mutex);
  install_mujoco_error_handler();
  mjVFS vfs;
  mj_defaultVFS(&vfs);
  const char* name = "demonstration.xml";
  if (mj_makeEmptyFileVFS(&vfs, name, static_cast<int>(xml.size())) != 0)
    throw ConfigError(what + ": no room for the model in MuJoCo's virtual file system");
  std::memcpy(vfs.filedata[mj_findFileVFS(&vfs, name)], xml.data(), xml.size());
  char error[2048] = {0};
  mjModel* m = nullptr;
  try {
    m = mj_loadXML(name, &vfs, error, sizeof(error));
  } catch (const std::exception& e) {
    mj_deleteVFS(&vfs);
    throw ConfigError(what + ": MuJoCo failed compiling its model: " + e.what());
  }
  mj_deleteVFS(&vfs);
  if (m == nullptr) {
    std::string msg = error;
    std::replace(msg.begin(), msg.end(), '\n', ' ');
    throw ConfigError(what + ": its model does not compile in MuJoCo " + std::string(mj_versionString()) + ": " + msg);
  }
  return m;
}

// `xml` with its <size> njmax and nconmax at most `rows` and `contacts`; empty when it asks for no
// more than that (or does not parse: the compiler says why).
std::string with_room(const std::string& xml, int rows, int contacts) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml.c_str(), xml.size()) != tinyxml2::XML_SUCCESS || doc.RootElement() == nullptr) return "";
  bool capped = false;
  for (tinyxml2::XMLElement* size = doc.RootElement()->FirstChildElement("size"); size != nullptr;
       size = size->NextSiblingElement("size"))
    for (const auto& [key, most] : {std::pair<const char*, int>{"njmax", rows}, {"nconmax", contacts}})
      if (size->IntAttribute(key, 0) > most) {
        size->SetAttribute(key, most);
        capped = true;
      }
  return capped ? mjcf_text(doc) : "";
}

}  // namespace

DemoReplay::DemoReplay(const std::string& xml, std::string what) : what_(std::move(what)) {
  // robosuite's models ask for room for 5,000 constraint rows and contacts (its base.xml's
  // <size>), and MuJoCo 2.2 sizes every mjData by them, the compiler's own included: efc_AR alone
  // is njmax^2 doubles, 200 MB zeroed twice per demo, most of what labelling a demo cost besides
  // rendering. A replay's states need a few hundred; the model is compiled with that room, and
  // compiled again as written the first time a state fills it (MuJoCo's CNSTRFULL or CONTACTFULL
  // warning), so no contact or constraint is ever cut.
  const std::string small = with_room(xml, kReplayConstraintRows, kReplayContacts);
  m_ = compile_demo_model(small.empty() ? xml : small, what_);
  if (!small.empty()) as_written_ = xml;
  d_ = mj_makeData(m_);
}

DemoReplay::~DemoReplay() {
  if (d_ != nullptr) mj_deleteData(d_);
  if (m_ != nullptr) mj_deleteModel(m_);
  for (mjModel* m : retired_) mj_deleteModel(m);
}

int DemoReplay::state_width() const { return 1 + m_->nq + m_->nv; }

void DemoReplay::set_state(const Eigen::VectorXd& row) {
  if (row.size() != state_width())
    throw ConfigError(what_ + ": a state has " + std::to_string(row.size()) + " values but its model has 1 + nq + nv = 1 + " +
                      std::to_string(m_->nq) + " + " + std::to_string(m_->nv) + " = " + std::to_string(state_width()));
  d_->time = row[0];
  std::copy(row.data() + 1, row.data() + 1 + m_->nq, d_->qpos);
  std::copy(row.data() + 1 + m_->nq, row.data() + row.size(), d_->qvel);
  mj_forward(m_, d_);
  const bool full = d_->warning[mjWARN_CONTACTFULL].number > 0 || d_->warning[mjWARN_CNSTRFULL].number > 0;
  if (full && !as_written_.empty()) {
    // The model as written; the smaller one stays alive, as callers may hold it (its names,
    // bodies and joints are the same).
    mjModel* m = compile_demo_model(as_written_, what_);
    as_written_.clear();
    mj_deleteData(d_);
    retired_.push_back(m_);
    m_ = m;
    d_ = mj_makeData(m_);
    set_state(row);
  }
}

int DemoReplay::id(int type, const std::string& name, const char* kind) const {
  const int i = mj_name2id(m_, type, name.c_str());
  if (i < 0) throw ConfigError(what_ + ": its model has no " + kind + " named '" + name + "'");
  return i;
}

Pose DemoReplay::body_pose(const std::string& body) const {
  const int b = id(mjOBJ_BODY, body, "body");
  return pose_from_matrix(d_->xpos + 3 * b, d_->xmat + 9 * b);
}

Pose DemoReplay::site_pose(const std::string& site) const {
  const int s = id(mjOBJ_SITE, site, "site");
  return pose_from_matrix(d_->site_xpos + 3 * s, d_->site_xmat + 9 * s);
}

double DemoReplay::joint_position(const std::string& joint) const {
  return d_->qpos[m_->jnt_qposadr[id(mjOBJ_JOINT, joint, "joint")]];
}

std::vector<Contact> DemoReplay::contacts() const {
  std::vector<Contact> out;
  auto body = [&](int geom) {
    const char* n = mj_id2name(m_, mjOBJ_BODY, m_->geom_bodyid[geom]);
    return std::string(n != nullptr ? n : "world");
  };
  for (int c = 0; c < d_->ncon; ++c) {
    const mjContact& k = d_->contact[c];
    Contact x;
    x.body_a = body(k.geom1);
    x.body_b = body(k.geom2);
    x.position = Vec3(k.pos[0], k.pos[1], k.pos[2]);
    x.normal = Vec3(k.frame[0], k.frame[1], k.frame[2]);
    x.distance = k.dist;
    mjtNum force[6];
    mj_contactForce(m_, d_, c, force);
    x.normal_force = std::abs(force[0]);
    out.push_back(std::move(x));
  }
  return out;
}

bool DemoReplay::touching(const std::string& a, const std::string& b, bool subtree) const {
  const int ba = id(mjOBJ_BODY, a, "body"), bb = id(mjOBJ_BODY, b, "body");
  auto in = [&](int body, int root) {
    if (!subtree) return body == root;
    for (int p = body; p > 0; p = m_->body_parentid[p])
      if (p == root) return true;
    return false;
  };
  for (int c = 0; c < d_->ncon; ++c) {
    const int g1 = m_->geom_bodyid[d_->contact[c].geom1], g2 = m_->geom_bodyid[d_->contact[c].geom2];
    if ((in(g1, ba) && g2 == bb) || (in(g2, ba) && g1 == bb)) return true;
  }
  return false;
}

}  // namespace densereward
