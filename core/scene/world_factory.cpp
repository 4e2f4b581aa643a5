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

// What an arm needs for pick-and-place episodes beyond being a valid URDF, and the names it must not
// share with the scene (the engines' world body; the bodies the scene sampler makes). Errors no
// seed can change: refused here, before the first attempt (and by `config check`), never retried.
void check_robot_for_episodes(const RobotSpec& robot, const std::string& file) {
  for (const LinkSpec& l : robot.links)
    if (l.name == "world" || l.name == "table" || l.name == "container" || l.name == "object" ||
        l.name.rfind("distractor", 0) == 0)
      throw ConfigError("robot '" + file + "' has a link named '" + l.name + "', a name the simulation gives " +
                        (l.name == "world" ? "its world body (remove the 'world' link and the fixed joint to the base: "
                                             "the base is welded to the world at robot.base_position)"
                                           : "a scene body (rename the link)"));
  if (robot.finger_joints.empty())
    throw ConfigError("robot.finger_joints is empty: episodes grasp with a parallel gripper; name its finger joint(s) "
                      "of '" + file + "' (prismatic)");
}

}  // namespace

const OptionTable<RobotSection>& robot_table() {
  using O = RobotSection;
  static const OptionTable<O> table =
      OptionTable<O>("robot", "the robot: URDF, end-effector, gripper, home pose")
          .text("urdf", &O::urdf, "robot URDF, relative to this config file")
          .text("mjcf", &O::mjcf, "robot MJCF instead of the URDF (read by MuJoCo's compiler), relative to this config file")
          .text("gripper_mjcf", &O::gripper_mjcf, "with mjcf: the gripper's own MJCF (robosuite's layout)")
          .text("gripper_attach", &O::gripper_attach, "with gripper_mjcf: the arm's body or site the gripper is fixed to")
          .text("ee_link", &O::ee_link, "tool centre point link")
          .texts("arm_joints", &O::arm_joints, "controlled arm joints (empty: every moving joint from base to ee_link)")
          .texts("finger_joints", &O::finger_joints, "prismatic gripper joints (mimic joints of these follow them)")
          .numbers("home", &O::home, {}, {}, "arm joint positions at the start of an episode (rad)")
          .vector("base_position", &O::base_position, {}, {}, "robot base in the world (m)")
          .number("base_yaw", &O::base_yaw, -O::kPi, O::kPi, "robot base rotation about z (rad)");
  return table;
}

const OptionTable<CameraSection>& camera_table() {
  using O = CameraSection;
  static const OptionTable<O> table =
      OptionTable<O>("cameras", "the cameras, rendered at every labelled frame")
          .text("name", &O::name, "camera name: images are <name>_image")
          .integer("width", &O::width, 16, 4096, "image width (px)")
          .integer("height", &O::height, 16, 4096, "image height (px)")
          .number("fovy", &O::fovy, 5.0, 150.0, "vertical field of view (deg)")
          .text("mount", &O::mount, "'world' or the robot link the camera is fixed to")
          .vector("position", &O::position, {}, {}, "camera position in the mount frame (m)")
          .vector("target", &O::target, {}, {}, "point looked at, in the mount frame (m)")
          .vector("up", &O::up, {}, {}, "image up direction, in the mount frame");
  return table;
}

const OptionTable<PhysicsSection>& physics_table() {
  using O = PhysicsSection;
  static const OptionTable<O> table =
      OptionTable<O>("physics", "the physics backend (simulator source)")
          .number("timestep", &O::timestep, 1e-4, 0.02, "physics step (s)")
          .number("control_hz", &O::control_hz, 1.0, 2000.0, "rate at which joint commands are sent (Hz)");
  return table;
}

std::vector<CameraSpec> camera_specs(const WorldConfig& config, const RobotSpec& robot) {
  std::vector<CameraSpec> cameras;
  for (const WorldConfig::Camera& c : config.cameras) {
    const CameraSection section = camera_table().read(c.keys, c.slot);
    CameraSpec cam;
    cam.name = section.name;
    cam.width = section.width;
    cam.height = section.height;
    cam.fovy_deg = section.fovy;
    cam.mount = section.mount;
    cam.position = section.position;
    cam.target = section.target;
    cam.up = section.up;
    if ((cam.target - cam.position).norm() < 1e-9)
      throw ConfigError(c.slot + ": position and target are the same point");
    // The image's up must be a direction, and not the viewing one (the image's roll would be undefined).
    if (cam.up.norm() < 1e-9) throw ConfigError(c.slot + ".up: [0, 0, 0] is no direction");
    if (cam.up.normalized().cross((cam.target - cam.position).normalized()).norm() < 1e-6)
      throw ConfigError(c.slot + ".up: it is parallel to the viewing direction (target - position), so the image's "
                                 "roll is undefined");
    if (cam.mount != "world") {
      bool found = false;
      for (const auto& l : robot.links) found = found || l.name == cam.mount;
      if (!found)
        throw ConfigError(c.slot + ".mount: '" + cam.mount + "' is neither 'world' nor a link of " + robot.source);
    }
    for (const auto& other : cameras)
      if (other.name == cam.name) throw ConfigError(c.slot + ".name: two cameras are named '" + cam.name + "'");
    cameras.push_back(cam);
  }

  return cameras;
}

WorldFactory::WorldFactory(const WorldConfig& config)
    : scene_(scene_options(config.scene)), library_(ObjectLibrary::load(config_file(config, "scene.object_library", scene_.object_library))) {
  for (const auto& n : scene_.objects) (void)library_.object(n, "scene.objects");
  for (const auto& n : scene_.containers) (void)library_.container(n, "scene.containers");
  const RobotSection r = robot_table().read(config.robot);
  RobotOptions ro;
  if (!r.mjcf.empty()) {
    if (config.where.count("robot.urdf") != 0)
      throw ConfigError(config.place("robot.mjcf") + ": robot.urdf and robot.mjcf are both given; a robot is read from one");
    ro.mjcf = config_file(config, "robot.mjcf", r.mjcf);
    ro.gripper_mjcf = config_file(config, "robot.gripper_mjcf", r.gripper_mjcf);
    ro.gripper_attach = r.gripper_attach;
  } else {
    if (!r.gripper_mjcf.empty() || !r.gripper_attach.empty())
      throw ConfigError(config.place(r.gripper_mjcf.empty() ? "robot.gripper_attach" : "robot.gripper_mjcf") +
                        ": a gripper MJCF goes with robot.mjcf; a URDF robot carries its gripper");
    ro.urdf = config_file(config, "robot.urdf", r.urdf);
  }
  ro.ee_link = r.ee_link;
  ro.arm_joints = r.arm_joints;
  ro.finger_joints = r.finger_joints;
  ro.home = r.home;
  ro.base_pose = Pose::Identity();
  ro.base_pose.translation() = r.base_position;
  ro.base_pose.linear() = Eigen::AngleAxisd(r.base_yaw, Vec3::UnitZ()).toRotationMatrix();
  robot_ = load_robot(ro);
  finish(config);
}

WorldFactory::WorldFactory(const WorldConfig& config, RobotSpec robot) : scene_(scene_options(config.scene)) {
  robot_ = std::move(robot);
  finish(config);
}

void WorldFactory::finish(const WorldConfig& config) {
  check_robot_for_episodes(robot_, robot_.source);
  kinematics_ = std::make_unique<RobotKinematics>(robot_);
  gripper_ = gripper_geometry(*kinematics_);

  cameras_ = camera_specs(config, robot_);

  if (config.appearance) {
    appearance_ = appearance_options(*config.appearance);
    textures_ = TextureSet(appearance_, config.base_dir);
  }

  if (config.physics) {
    const PhysicsSection p = physics_table().read(*config.physics);
    timestep_ = p.timestep;
    const double control_dt = 1.0 / p.control_hz;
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
