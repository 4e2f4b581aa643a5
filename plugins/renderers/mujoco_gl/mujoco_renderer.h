// mujoco_gl: one renderer for every physics backend. It builds a visual twin of the WorldSpec in
// MuJoCo (every robot link and scene body a mocap body carrying its visual geometry), poses it
// from whatever engine runs the episode, and draws it with MuJoCo's OpenGL renderer in a headless
// EGL context (Mesa llvmpipe on a CPU-only machine). Images from different engines in the same
// state are therefore identical. The plugin's entry file and the benchmark that measures it
// against MuJoCo's renderer used directly both link mujoco_renderer.cpp.
#pragma once

#include <EGL/egl.h>
#include <mujoco/mujoco.h>

#include <string>
#include <vector>

#include "densereward/params.h"
#include "densereward/renderer.h"
#include "mjcf_builder.h"

namespace densereward {
namespace mujoco_gl_detail {

// A headless OpenGL (compatibility profile: MuJoCo 2.2 draws with fixed-function GL) context.
// A context can be current in one thread at a time, so each use binds it (Bound) and lets it go
// again: a renderer may then be built in one thread and used in another (MPC's lanes), one at a time.
class EglContext {
 public:
  ~EglContext();
  Status create();
  // Binds the context to the calling thread; an error when that fails (e.g. another thread holds it).
  [[nodiscard]] Status make_current() const;
  void release() const;

  // The context bound for a scope.
  class Bound {
   public:
    explicit Bound(const EglContext& c) : c_(c), status_(c.make_current()) {}
    ~Bound() { c_.release(); }
    Bound(const Bound&) = delete;
    Bound& operator=(const Bound&) = delete;
    [[nodiscard]] const Status& status() const { return status_; }

   private:
    const EglContext& c_;
    Status status_;
  };

 private:
  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext context_ = EGL_NO_CONTEXT;
};

// Segments of MuJoCo's spheres, cylinders and capsules: around (slices) and along (stacks).
struct Tessellation {
  int slices = 28, stacks = 16;
};

class MujocoRenderer final : public Renderer {
 public:
  using Interface = Renderer;
  static constexpr const char* kName = "mujoco_gl";
  static constexpr const char* kDoc =
      "MuJoCo's OpenGL renderer over a visual twin of the scene, headless through EGL";
  static ParamList declare_params();
  explicit MujocoRenderer(const Params& p);
  ~MujocoRenderer() override;

  Status build(const WorldSpec& world, const std::vector<CameraSpec>& cameras) override;
  Status render(const std::vector<Pose>& links, const std::vector<Pose>& bodies, int camera,
                Image& rgb, DepthImage* depth) override;
  CameraIntrinsics intrinsics(int camera) const override;
  Pose camera_pose(int camera) const override;

  // The segments a build draws with: `slices` when positive (stacks in MuJoCo's proportion),
  // otherwise from the largest camera's side (see the `slices` parameter).
  static Tessellation tessellation(int slices, int largest_side);
  [[nodiscard]] const Tessellation& tessellation() const { return tessellation_; }

  // For the benchmark that draws the same model with MuJoCo's API directly.
  [[nodiscard]] const mjModel* model() const { return m_; }
  [[nodiscard]] mjData* data() const { return d_; }
  [[nodiscard]] mjrContext* gl_context() { return &con_; }
  [[nodiscard]] mjvScene* scene() { return &scn_; }
  [[nodiscard]] mjvOption* options() { return &opt_; }
  [[nodiscard]] const EglContext& egl() const { return egl_; }  // bind it (Bound) to draw directly

 private:
  static std::string camera_xml(const CameraSpec& c);
  // Frees the previous episode's model, data, scene and GL objects (the EGL context stays: one
  // per renderer, made on the first build). Without this every build() kept ~17 MB.
  void release();
  Status build_impl(const WorldSpec& world, const std::vector<CameraSpec>& cameras);

  bool shadows_, reflections_;
  bool scene_shadows_ = false;  // shadows_, or a light of this world casts one
  int multisample_;
  bool skybox_;
  int shadow_size_;
  int slices_;
  Tessellation tessellation_;
  std::vector<double> background_;
  std::vector<CameraSpec> cameras_;
  std::vector<int> camera_link_;  // robot link index a camera is mounted on, -1 for the world
  std::vector<int> link_mocap_, body_mocap_, camera_body_mocap_;
  mjModel* m_ = nullptr;
  mjData* d_ = nullptr;
  EglContext egl_;
  mjvOption opt_{};
  mjvScene scn_{};
  mjrContext con_{};
  bool context_ready_ = false;
  bool egl_ready_ = false;
  std::vector<unsigned char> rgb_buffer_;
  std::vector<float> depth_buffer_;
};

}  // namespace mujoco_gl_detail
using mujoco_gl_detail::EglContext;
using mujoco_gl_detail::MujocoRenderer;
}  // namespace densereward
