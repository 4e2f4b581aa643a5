#include "core/scene/world_factory.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "core/common/errors.h"
#include "core/common/files.h"
#include "core/robot/robot_loader.h"
#include "core/scene/body_extent.h"

namespace fs = std::filesystem;

namespace densereward {
namespace {

std::string resolve(const std::string& base_dir, const std::string& path) {
  if (path.empty() || fs::path(path).is_absolute() || base_dir.empty()) return path;
  return (fs::path(base_dir) / path).lexically_normal().string();
}

// The file a config key names (a relative path starts at the config's folder). When it does not
// exist: a ConfigError naming the key and its line, and where the shipped file of that name lies (a
// config copied out of configs/ no longer finds the robots and objects beside it).
std::string config_file(const WorldConfig& c, const std::string& key, const std::string& value) {
  const std::string path = resolve(c.base_dir, value);
  std::error_code ec;
  if (path.empty() || fs::exists(path, ec)) return path;
  const bool relative = !fs::path(value).is_absolute();
  std::string msg = c.place(key) + ": '" + value + "'" +
                    (relative ? " (relative to the config's folder, " + c.base_dir + ")" : std::string()) +
                    " does not exist";
  const std::string shipped = relative ? shipped_file("configs/" + value) : std::string();
  if (!shipped.empty())
    msg += "; the shipped one is " + shipped + ": set " + key + " to that path, or copy the shipped folder " +
           fs::path(shipped).parent_path().string() + " beside the config";
  throw ConfigError(msg);
}

Vec3 vec3(const Params& p, const std::string& key, const std::string& where) {
  const auto& v = p.get_doubles(key);
  if (v.size() != 3) throw ConfigError(where + "." + key + " needs 3 numbers, got " + std::to_string(v.size()));
  return Vec3(v[0], v[1], v[2]);
}

// What an arm needs for pick-and-place episodes beyond being a valid URDF, and the names it must not
// share with the scene (the engines' world body; the bodies the scene sampler makes). Errors no
// seed can change: refused here, before the first attempt (and by `config check`), never retried.
void check_robot_for_episodes(const RobotSpec& robot, const std::string& urdf) {
  for (const LinkSpec& l : robot.links)
    if (l.name == "world" || l.name == "table" || l.name == "container" || l.name == "object" ||
        l.name.rfind("distractor", 0) == 0)
      throw ConfigError("robot URDF '" + urdf + "' has a link named '" + l.name + "', a name the simulation gives " +
                        (l.name == "world" ? "its world body (remove the 'world' link and the fixed joint to the base: "
                                             "the base is welded to the world at robot.base_position)"
                                           : "a scene body (rename the link)"));
  if (robot.finger_joints.empty())
    throw ConfigError("robot.finger_joints is empty: episodes grasp with a parallel gripper; name its finger joint(s) "
                      "of '" + urdf + "' (prismatic)");
}

}  // namespace

WorldFactory::WorldFactory(const WorldConfig& config)
    : scene_(scene_options(config.scene)), library_(ObjectLibrary::load(config_file(config, "scene.object_library", scene_.object_library))) {
  for (const auto& n : scene_.objects) (void)library_.object(n, "scene.objects");
  for (const auto& n : scene_.containers) (void)library_.container(n, "scene.containers");
  const Params& r = config.robot;
  RobotOptions ro;
  ro.urdf = config_file(config, "robot.urdf", r.get_string("urdf"));
  ro.ee_link = r.get_string("ee_link");
  ro.arm_joints = r.get_strings("arm_joints");
  ro.finger_joints = r.get_strings("finger_joints");
  ro.home = r.get_doubles("home");
  ro.base_pose = Pose::Identity();
  ro.base_pose.translation() = vec3(r, "base_position", "robot");
  ro.base_pose.linear() = Eigen::AngleAxisd(r.get_double("base_yaw"), Vec3::UnitZ()).toRotationMatrix();
  robot_ = load_robot(ro);
  check_robot_for_episodes(robot_, ro.urdf);
  kinematics_ = std::make_unique<RobotKinematics>(robot_);
  gripper_ = gripper_geometry(*kinematics_);

  for (const WorldConfig::Camera& c : config.cameras) {
    CameraSpec cam;
    const Params& p = c.keys;
    cam.name = p.get_string("name");
    cam.width = static_cast<int>(p.get_int("width"));
    cam.height = static_cast<int>(p.get_int("height"));
    cam.fovy_deg = p.get_double("fovy");
    cam.mount = p.get_string("mount");
    cam.position = vec3(p, "position", c.slot);
    cam.target = vec3(p, "target", c.slot);
    cam.up = vec3(p, "up", c.slot);
    if ((cam.target - cam.position).norm() < 1e-9)
      throw ConfigError(c.slot + ": position and target are the same point");
    if (cam.mount != "world") {
      bool found = false;
      for (const auto& l : robot_.links) found = found || l.name == cam.mount;
      if (!found)
        throw ConfigError(c.slot + ".mount: '" + cam.mount + "' is neither 'world' nor a link of " + ro.urdf);
    }
    for (const auto& other : cameras_)
      if (other.name == cam.name) throw ConfigError(c.slot + ".name: two cameras are named '" + cam.name + "'");
    cameras_.push_back(cam);
  }

  if (config.appearance) {
    appearance_ = appearance_options(*config.appearance);
    textures_ = TextureSet(appearance_, config.base_dir);
  }

  if (config.physics) {
    timestep_ = config.physics->get_double("timestep");
    const double control_dt = 1.0 / config.physics->get_double("control_hz");
    steps_per_control_ = static_cast<int>(std::lround(control_dt / timestep_));
    if (steps_per_control_ < 1 || std::abs(steps_per_control_ * timestep_ - control_dt) > 1e-9)
      throw ConfigError("physics.control_hz: the control period (" + std::to_string(control_dt) +
                        " s) must be a whole number of physics steps of " + std::to_string(timestep_) + " s");
  }
}

WorldSpec WorldFactory::make_for(std::uint64_t seed, const std::string& object, const std::string& container,
                                 SceneInstance& scene) const {
  SceneOptions o = scene_;
  o.objects = {object};
  o.containers = {container};
  (void)library_.object(object, "mpc.tasks");
  (void)library_.container(container, "mpc.container");
  scene = sample_scene(o, library_, *kinematics_, seed);
  apply_appearance(appearance_, textures_, cameras_, seed, scene);
  return world_of(scene);
}

WorldSpec WorldFactory::make(std::uint64_t seed, SceneInstance& scene) const {
  scene = sample_scene(scene_, library_, *kinematics_, seed);
  apply_appearance(appearance_, textures_, cameras_, seed, scene);
  return world_of(scene);
}

WorldSpec WorldFactory::world_of(const SceneInstance& scene) const {
  WorldSpec w;
  w.robot = robot_;
  if (!scene.robot_rgb_offset.isZero())
    for (LinkSpec& l : w.robot.links)
      for (Geometry& g : l.visuals)
        for (int k = 0; k < 3; ++k) g.rgba[k] = std::clamp(g.rgba[k] + scene.robot_rgb_offset[k], 0.0f, 1.0f);
  w.bodies = scene.bodies;
  w.lights = scene.lights;
  w.timestep = timestep_;
  return w;
}

}  // namespace densereward
