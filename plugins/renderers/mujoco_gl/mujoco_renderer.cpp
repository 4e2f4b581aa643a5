#include "mujoco_renderer.h"

#include <EGL/eglext.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>

#include "densereward/number_text.h"

namespace densereward {
namespace mujoco_gl_detail {
namespace {

std::string egl_error_text() {
  std::ostringstream os;
  os << "EGL error 0x" << std::hex << eglGetError();
  return os.str();
}

}  // namespace

EglContext::~EglContext() {
  if (display_ != EGL_NO_DISPLAY) {
    eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    if (context_ != EGL_NO_CONTEXT) eglDestroyContext(display_, context_);
    // No eglTerminate: the surfaceless display is one per process, shared by every renderer
    // (one per worker); terminating it would pull the contexts from under the others.
  }
}

Status EglContext::create() {
  auto get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      eglGetProcAddress("eglGetPlatformDisplayEXT"));
  std::string tried;
  if (get_platform_display != nullptr) {
    display_ = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (display_ == EGL_NO_DISPLAY || !eglInitialize(display_, nullptr, nullptr)) {
      tried += "surfaceless platform: " + egl_error_text() + "; ";
      display_ = EGL_NO_DISPLAY;
      auto query_devices =
          reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
      EGLDeviceEXT devices[8];
      EGLint count = 0;
      if (query_devices != nullptr && query_devices(8, devices, &count) && count > 0) {
        display_ = get_platform_display(EGL_PLATFORM_DEVICE_EXT, devices[0], nullptr);
        if (display_ == EGL_NO_DISPLAY || !eglInitialize(display_, nullptr, nullptr)) {
          tried += "device platform: " + egl_error_text() + "; ";
          display_ = EGL_NO_DISPLAY;
        }
      } else {
        tried += "no EGL devices; ";
      }
    }
  } else {
    tried += "eglGetPlatformDisplayEXT is missing; ";
  }
  if (display_ == EGL_NO_DISPLAY)
    return Status::error("cannot create a headless OpenGL context (" + tried +
                         "install libegl-mesa0 and libgl1-mesa-dri)");
  const EGLint attribs[] = {EGL_RED_SIZE, 8, EGL_GREEN_SIZE, 8, EGL_BLUE_SIZE, 8,
                            EGL_ALPHA_SIZE, 8, EGL_DEPTH_SIZE, 24, EGL_STENCIL_SIZE, 8,
                            EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_SURFACE_TYPE,
                            EGL_PBUFFER_BIT, EGL_NONE};
  EGLConfig config;
  EGLint n = 0;
  if (!eglChooseConfig(display_, attribs, &config, 1, &n) || n < 1)
    return Status::error("no EGL config with RGBA8, depth 24 and OpenGL: " + egl_error_text());
  if (!eglBindAPI(EGL_OPENGL_API)) return Status::error("eglBindAPI(OpenGL): " + egl_error_text());
  context_ = eglCreateContext(display_, config, EGL_NO_CONTEXT, nullptr);
  if (context_ == EGL_NO_CONTEXT) return Status::error("eglCreateContext: " + egl_error_text());
  return Status::ok();
}

Status EglContext::make_current() const {
  if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_))
    return Status::error("eglMakeCurrent: " + egl_error_text() +
                         " (is the renderer in use by another thread? one thread at a time may use it)");
  return Status::ok();
}

void EglContext::release() const {
  if (display_ != EGL_NO_DISPLAY) eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
}

ParamList MujocoRenderer::declare_params() {
  return {param_bool("shadows", false, "cast shadows (about 2-3x slower on a CPU renderer)"),
          param_bool("reflections", false, "reflective table"),
          param_int("multisample", 0, 0, 16, "MSAA samples of the offscreen buffer (0 = off)"),
          param_bool("skybox", false, "draw a sky gradient behind the scene"),
          param_int("shadow_size", 1024, 256, 8192, "shadow map size when shadows are on"),
          param_int("slices", 0, 0, 256,
                    "segments around a sphere or cylinder (0: from the largest camera, MuJoCo's 28 at "
                    "224 px and above, fewer below at the same chord error in pixels)"),
          param_doubles("background", {0.55, 0.6, 0.68}, 0.0, 1.0,
                        "RGB of everything behind the scene")};
}
MujocoRenderer::MujocoRenderer(const Params& p)
    : shadows_(p.get_bool("shadows")), reflections_(p.get_bool("reflections")),
      multisample_(static_cast<int>(p.get_int("multisample"))), skybox_(p.get_bool("skybox")),
      shadow_size_(static_cast<int>(p.get_int("shadow_size"))),
      slices_(static_cast<int>(p.get_int("slices"))),
      background_(p.get_doubles("background")) {
  if (background_.size() != 3) throw std::invalid_argument("background needs 3 values (RGB)");
  mjcf::install_error_handlers();
}
MujocoRenderer::~MujocoRenderer() { release(); }

Status MujocoRenderer::build(const WorldSpec& world, const std::vector<CameraSpec>& cameras) {
  try {
    return build_impl(world, cameras);
  } catch (const std::exception& e) {
    return Status::error(std::string("mujoco_gl: ") + e.what());
  }
}

Status MujocoRenderer::render(const std::vector<Pose>& links, const std::vector<Pose>& bodies, int camera,
                              Image& rgb, DepthImage* depth) {
  if (!m_) return Status::error("mujoco_gl: build() first");
  if (camera < 0 || camera >= static_cast<int>(cameras_.size()))
    return Status::error("mujoco_gl: no camera #" + std::to_string(camera));
  if (links.size() != link_mocap_.size() || bodies.size() != body_mocap_.size())
    return Status::error("mujoco_gl: got " + std::to_string(links.size()) + " link and " +
                         std::to_string(bodies.size()) + " body poses for a world of " +
                         std::to_string(link_mocap_.size()) + " links and " +
                         std::to_string(body_mocap_.size()) + " bodies");
  try {
    auto set = [&](int mocap, const Pose& p) {
      const Quat q(p.linear());
      for (int k = 0; k < 3; ++k) d_->mocap_pos[3 * mocap + k] = p.translation()[k];
      d_->mocap_quat[4 * mocap] = q.w();
      d_->mocap_quat[4 * mocap + 1] = q.x();
      d_->mocap_quat[4 * mocap + 2] = q.y();
      d_->mocap_quat[4 * mocap + 3] = q.z();
    };
    for (size_t i = 0; i < links.size(); ++i) set(link_mocap_[i], links[i]);
    for (size_t i = 0; i < bodies.size(); ++i) set(body_mocap_[i], bodies[i]);
    for (size_t i = 0; i < camera_link_.size(); ++i)
      set(camera_body_mocap_[i], camera_link_[i] < 0 ? Pose::Identity()
                                                     : links[static_cast<size_t>(camera_link_[i])]);
    mj_kinematics(m_, d_);
    mj_camlight(m_, d_);

    const EglContext::Bound bound(egl_);
    if (!bound.status()) return Status::error("mujoco_gl: " + bound.status().message());
    const CameraSpec& c = cameras_[static_cast<size_t>(camera)];
    mjvCamera cam;
    mjv_defaultCamera(&cam);
    cam.type = mjCAMERA_FIXED;
    cam.fixedcamid = camera;
    mjv_updateScene(m_, d_, &opt_, nullptr, &cam, mjCAT_ALL, &scn_);
    scn_.flags[mjRND_SHADOW] = scene_shadows_ ? 1 : 0;
    scn_.flags[mjRND_REFLECTION] = reflections_ ? 1 : 0;
    scn_.flags[mjRND_SKYBOX] = skybox_ ? 1 : 0;
    const mjrRect viewport{0, 0, c.width, c.height};
    mjr_setBuffer(mjFB_OFFSCREEN, &con_);
    mjr_render(viewport, &scn_, &con_);
    rgb_buffer_.resize(static_cast<size_t>(c.width) * c.height * 3);
    depth_buffer_.resize(static_cast<size_t>(c.width) * c.height);
    mjr_readPixels(rgb_buffer_.data(), depth ? depth_buffer_.data() : nullptr, viewport, &con_);

    // OpenGL reads bottom-up; images are top-down.
    rgb.width = c.width;
    rgb.height = c.height;
    rgb.channels = 3;
    rgb.pixels.resize(rgb_buffer_.size());
    const size_t row = static_cast<size_t>(c.width) * 3;
    for (int y = 0; y < c.height; ++y)
      std::memcpy(rgb.pixels.data() + static_cast<size_t>(y) * row,
                  rgb_buffer_.data() + static_cast<size_t>(c.height - 1 - y) * row, row);
    if (depth) {
      // Depth-buffer values in [0,1] to metres along the optical axis.
      const double extent = m_->stat.extent;
      const double znear = m_->vis.map.znear * extent, zfar = m_->vis.map.zfar * extent;
      depth->width = c.width;
      depth->height = c.height;
      depth->metres.resize(depth_buffer_.size());
      for (int y = 0; y < c.height; ++y)
        for (int x = 0; x < c.width; ++x) {
          const double z = depth_buffer_[static_cast<size_t>(c.height - 1 - y) * c.width + x];
          depth->metres[static_cast<size_t>(y) * c.width + x] =
              static_cast<float>(znear / (1.0 - z * (1.0 - znear / zfar)));
        }
    }
  } catch (const std::exception& e) {
    return Status::error(std::string("mujoco_gl: ") + e.what());
  }
  return Status::ok();
}

CameraIntrinsics MujocoRenderer::intrinsics(int camera) const {
  const CameraSpec& c = cameras_.at(static_cast<size_t>(camera));
  CameraIntrinsics k;
  k.width = c.width;
  k.height = c.height;
  k.fy = 0.5 * c.height / std::tan(0.5 * c.fovy_deg * M_PI / 180.0);
  k.fx = k.fy;
  // Pixel (u, v) by index: the centre of the image is at ((w-1)/2, (h-1)/2).
  k.cx = 0.5 * (c.width - 1);
  k.cy = 0.5 * (c.height - 1);
  return k;
}

Pose MujocoRenderer::camera_pose(int camera) const {
  // MuJoCo cameras look along -z with y up; the pinhole frame has y down and z forward.
  const mjtNum* R = d_->cam_xmat + 9 * camera;
  Eigen::Matrix3d mj;
  mj << R[0], R[1], R[2], R[3], R[4], R[5], R[6], R[7], R[8];
  Pose p = Pose::Identity();
  p.linear().col(0) = mj.col(0);
  p.linear().col(1) = -mj.col(1);
  p.linear().col(2) = -mj.col(2);
  p.translation() = Vec3(d_->cam_xpos[3 * camera], d_->cam_xpos[3 * camera + 1], d_->cam_xpos[3 * camera + 2]);
  return p;
}

std::string MujocoRenderer::camera_xml(const CameraSpec& c) {
  const Vec3 forward = (c.target - c.position).normalized();
  Vec3 right = forward.cross(c.up);
  if (right.norm() < 1e-9) right = forward.cross(Vec3::UnitX());
  right.normalize();
  const Vec3 up = right.cross(forward);
  return "<camera name=\"" + c.name + "\" pos=\"" + mjcf::vec_text(c.position) + "\" xyaxes=\"" +
         mjcf::vec_text(right) + " " + mjcf::vec_text(up) + "\" fovy=\"" + number_text(c.fovy_deg) + "\"/>";
}

Tessellation MujocoRenderer::tessellation(int slices, int largest_side) {
  // MuJoCo's defaults (28 slices, 16 stacks) at 224 px. A polygon of n sides is off its circle
  // by r (1 - cos(pi / n)), about r pi^2 / (2 n^2): in pixels that grows with the image's side
  // and falls with n^2, so n ~ sqrt(side) keeps the error of the default at 224 px. Drawing on
  // a CPU renderer costs about as much per vertex as per pixel at these sizes, so a 96 px image
  // of 18 x 10 segments renders in about half the time of 28 x 16.
  constexpr int kSlices = 28, kStacks = 16, kSide = 224;
  if (slices > 0) return {slices, std::max(3, static_cast<int>(std::lround(slices * double(kStacks) / kSlices)))};
  const double f = std::sqrt(std::min(1.0, static_cast<double>(largest_side) / kSide));
  return {std::max(8, static_cast<int>(std::lround(kSlices * f))), std::max(6, static_cast<int>(std::lround(kStacks * f)))};
}

void MujocoRenderer::release() {
  if (context_ready_) {
    const EglContext::Bound bound(egl_);
    mjr_freeContext(&con_);
    mjv_freeScene(&scn_);
    context_ready_ = false;
  }
  if (d_) mj_deleteData(d_);
  if (m_) mj_deleteModel(m_);
  d_ = nullptr;
  m_ = nullptr;
}

Status MujocoRenderer::build_impl(const WorldSpec& world, const std::vector<CameraSpec>& cameras) {
  if (cameras.empty()) return Status::error("mujoco_gl: no cameras configured");
  release();
  cameras_ = cameras;
  mjcf::MeshAssets assets;
  mjcf::MaterialAssets materials;
  std::ostringstream bodies;
  int width = 0, height = 0;
  for (const auto& c : cameras) {
    width = std::max(width, c.width);
    height = std::max(height, c.height);
  }
  camera_link_.clear();
  for (const auto& c : cameras) {
    int link = -1;
    for (size_t i = 0; i < world.robot.links.size(); ++i)
      if (world.robot.links[i].name == c.mount) link = static_cast<int>(i);
    if (c.mount != "world" && link < 0)
      return Status::error("camera '" + c.name + "' is mounted on '" + c.mount +
                           "', which is neither 'world' nor a link of the robot");
    camera_link_.push_back(link);
  }
  const std::string no_collide = "contype=\"0\" conaffinity=\"0\" group=\"1\"";
  auto write_body = [&](const std::string& name, const std::vector<Geometry>& geoms) {
    bodies << "<body name=\"" << name << "\" mocap=\"true\">\n";
    int k = 0;
    for (const Geometry& g : geoms)
      bodies << "  " << mjcf::geom_xml(g, name + "_v" + std::to_string(k++), no_collide, assets, &materials) << "\n";
    bodies << "</body>\n";
  };
  for (const LinkSpec& l : world.robot.links) write_body(l.name, l.visuals);
  for (const BodySpec& b : world.bodies) write_body(b.name, b.visuals.empty() ? b.geoms : b.visuals);
  // Each camera sits in its own mocap body, declared in camera order (so MuJoCo's camera ids
  // are our indices); render() places the body at the world origin or on the mount link.
  std::ostringstream cams;
  for (size_t i = 0; i < cameras.size(); ++i)
    cams << "<body name=\"__camera" << i << "\" mocap=\"true\">" << camera_xml(cameras[i]) << "</body>\n";
  std::ostringstream lights;
  scene_shadows_ = shadows_;
  for (const LightSpec& l : world.lights) {
    const bool cast = shadows_ || l.cast_shadow;
    scene_shadows_ = scene_shadows_ || cast;
    lights << "<light pos=\"" << mjcf::vec_text(l.position) << "\" dir=\""
           << mjcf::vec_text(l.direction.normalized()) << "\" diffuse=\"" << l.diffuse.x() << " "
           << l.diffuse.y() << " " << l.diffuse.z() << "\" specular=\"" << l.specular.x() << " " << l.specular.y()
           << " " << l.specular.z() << "\" castshadow=\"" << (cast ? "true" : "false") << "\" directional=\""
           << (l.directional ? "true" : "false") << "\"/>\n";
  }
  tessellation_ = tessellation(slices_, std::max(width, height));
  const Tessellation& tess = tessellation_;
  std::ostringstream xml;
  xml << "<mujoco model=\"densereward_visual\">\n"
      << "<compiler angle=\"radian\"/>\n"
      // A fixed extent: the clip planes scale with it (near = 1 cm, far = 50 m), so a wrist
      // camera sees fingers a few centimetres away whatever the size of the scene.
      << "<statistic extent=\"1\" center=\"0.4 0 0.2\"/>\n"
      << "<visual><global offwidth=\"" << width << "\" offheight=\"" << height << "\"/>"
      << "<quality offsamples=\"" << multisample_ << "\" shadowsize=\"" << shadow_size_ << "\" numslices=\""
      << tess.slices << "\" numstacks=\"" << tess.stacks << "\"/>"
      << "<headlight ambient=\"0.35 0.35 0.35\" diffuse=\"0.4 0.4 0.4\" specular=\"0.1 0.1 0.1\"/>"
      << "<map znear=\"0.01\" zfar=\"50\"/></visual>\n"
      << "<asset>\n" << assets.xml() << materials.xml()
      << "<texture name=\"sky\" type=\"skybox\" builtin=\"gradient\" rgb1=\"" << background_[0] << " "
      << background_[1] << " " << background_[2] << "\" rgb2=\"0.1 0.1 0.12\" width=\"64\" height=\"64\"/>\n"
      << "</asset>\n"
      << "<worldbody>\n" << lights.str() << bodies.str() << cams.str() << "</worldbody>\n"
      << "</mujoco>\n";
  Result<mjModel*> compiled = mjcf::compile(xml.str());
  if (!compiled) return Status::error("mujoco_gl: " + compiled.message());
  m_ = *compiled;
  materials.fill_images(m_);
  // Fog colour doubles as the clear colour of the offscreen buffer.
  m_->vis.rgba.fog[0] = static_cast<float>(background_[0]);
  m_->vis.rgba.fog[1] = static_cast<float>(background_[1]);
  m_->vis.rgba.fog[2] = static_cast<float>(background_[2]);
  d_ = mj_makeData(m_);
  link_mocap_.clear();
  body_mocap_.clear();
  for (const LinkSpec& l : world.robot.links)
    link_mocap_.push_back(m_->body_mocapid[mj_name2id(m_, mjOBJ_BODY, l.name.c_str())]);
  for (const BodySpec& b : world.bodies)
    body_mocap_.push_back(m_->body_mocapid[mj_name2id(m_, mjOBJ_BODY, b.name.c_str())]);
  camera_body_mocap_.clear();
  for (size_t i = 0; i < cameras.size(); ++i)
    camera_body_mocap_.push_back(
        m_->body_mocapid[mj_name2id(m_, mjOBJ_BODY, ("__camera" + std::to_string(i)).c_str())]);

  if (!egl_ready_) {
    if (Status s = egl_.create(); !s) return s;
    egl_ready_ = true;
  }
  const EglContext::Bound bound(egl_);
  if (!bound.status()) return Status::error("mujoco_gl: " + bound.status().message());
  mjv_defaultOption(&opt_);
  mjv_defaultScene(&scn_);
  mjv_makeScene(m_, &scn_, 2000);
  mjr_defaultContext(&con_);
  mjr_makeContext(m_, &con_, mjFONTSCALE_100);
  context_ready_ = true;
  mjr_setBuffer(mjFB_OFFSCREEN, &con_);
  if (con_.currentBuffer != mjFB_OFFSCREEN)
    return Status::error("mujoco_gl: the offscreen framebuffer is not supported by this GL driver");
  return Status::ok();
}

}  // namespace mujoco_gl_detail
}  // namespace densereward
