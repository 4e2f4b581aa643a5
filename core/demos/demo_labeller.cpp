#include "core/demos/demo_labeller.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "core/common/errors.h"
#include "core/common/seed_hash.h"
#include "core/episode/contact_probe.h"
#include "core/episode/episode_tracker.h"
#include "core/episode/task_outcome.h"
#include "core/kinematics/robot_kinematics.h"
#include "core/robot/mjcf_robot.h"
#include "core/robot/robot_loader.h"
#include "core/scene/body_extent.h"

namespace fs = std::filesystem;

namespace densereward {

DemoScene robosuite_scene(const std::string& env) {
  DemoScene s;
  if (env == "Lift") {
    s.object = "cube_main";
    s.instruction = "lift the cube";
  } else if (env == "PickPlaceCan") {
    s.object = "Can_main";
    s.table = "bin1";  // the can starts in one bin and goes to a quarter of the other
    s.container = "bin2";
    // robosuite's target for the can: the centre of bin2's quarter at +x, +y (bin_size 0.39 x 0.49 m).
    s.container_centre = Vec3(0.39 / 4, 0.49 / 4, 0);
    s.instruction = "pick up the can and put it in the bin";
  } else {
    throw ConfigError("robosuite environment '" + env +
                      "': its object and container have no known names; give them with --object and --container");
  }
  return s;
}

namespace {

Pose translation(const Vec3& v) {
  Pose p = Pose::Identity();
  p.translation() = v;
  return p;
}

BodySpec scene_body(const mjModel* m, const std::string& name, BodySpec::Role role, bool dynamic, const Pose& pose,
                    const std::string& what) {
  const MjcfBody read = mjcf_body(m, name, what);
  BodySpec b;
  b.name = name;
  b.role = role;
  b.dynamic = dynamic;
  b.pose = pose;
  b.geoms = read.collisions;
  b.visuals = read.visuals;
  b.inertial = read.inertial;
  if (b.geoms.empty()) throw ConfigError(what + ": body '" + name + "' has no geom that collides");
  return b;
}

}  // namespace

LabelledDemo label_demo(const RobosuiteDemo& demo, const std::string& file, const DemoLabelOptions& o) {
  const std::string what = "'" + file + "' " + demo.name;
  const DemoScene& names = o.scene;
  LabelledDemo out;
  const Mujoco22Mjcf xml = mjcf_for_mujoco22(demo.model_xml, o.asset_dirs, what);
  out.changes = xml.changes;
  DemoReplay replay(mjcf_without_textures(xml.xml, what), what);
  if (demo.states.cols() != replay.state_width())
    throw ConfigError(what + ": its states have " + std::to_string(demo.states.cols()) +
                      " columns but its model has 1 + nq + nv = " + std::to_string(replay.state_width()));
  const mjModel* m = replay.model();

  // The robot model of the demo's robot, as every engine gets it.
  RobotSpec robot = mjcf_robot_subtree(m, names.robot_root, names.finger_joints, what);
  RobotOptions ro;
  ro.mjcf = what;
  ro.ee_link = names.ee_link;
  ro.finger_joints = names.finger_joints;
  // The home pose is where the demo starts: the first state's arm joints.
  replay.set_state(demo.states.row(0).transpose());
  for (const std::string& j : arm_joints_to(robot, names.ee_link)) ro.home.push_back(replay.joint_position(j));
  apply_robot_options(robot, ro);
  const RobotKinematics kin(robot);
  // A finger negated by the MJCF reading (robosuite's right finger) reads with that sign.
  std::vector<double> finger_sign;
  for (const std::string& f : robot.finger_joints) {
    const int j = mj_name2id(m, mjOBJ_JOINT, f.c_str());
    const Vec3 file_axis(m->jnt_axis[3 * j], m->jnt_axis[3 * j + 1], m->jnt_axis[3 * j + 2]);
    for (const JointSpec& js : robot.joints)
      if (js.name == f) finger_sign.push_back(js.axis.dot(file_axis) < 0 ? -1.0 : 1.0);
  }
  // Each link's frame in its body's: the body's joint anchor (mjcf_robot.h).
  std::vector<Pose> anchor;
  for (const LinkSpec& l : robot.links) {
    const int b = mj_name2id(m, mjOBJ_BODY, l.name.c_str());
    Vec3 a = Vec3::Zero();
    if (m->body_jntnum[b] == 1) {
      const int j = m->body_jntadr[b];
      a = Vec3(m->jnt_pos[3 * j], m->jnt_pos[3 * j + 1], m->jnt_pos[3 * j + 2]);
    }
    anchor.push_back(translation(a));
  }

  // The scene: the table, the object, the container, where the first state has them.
  WorldSpec world;
  world.robot = robot;
  world.bodies.push_back(scene_body(m, names.table, BodySpec::Role::kTable, false, replay.body_pose(names.table), what));
  world.bodies.push_back(scene_body(m, names.object, BodySpec::Role::kObject, true, replay.body_pose(names.object), what));
  const int table = 0, object = 1;
  int container = -1;
  if (!names.container.empty()) {
    world.bodies.push_back(
        scene_body(m, names.container, BodySpec::Role::kContainer, false, replay.body_pose(names.container), what));
    container = 2;
  }
  ContactProbe probe(world, object, table, o.episode.impact_force);
  probe.set_baseline(replay.contacts());

  // The tracker, started as an episode's is.
  const Pose object0 = replay.body_pose(names.object);
  // The object rests on its support at the start: its lowest point is the support's top there (a
  // bin's floor, not its walls' top).
  const double table_top = z_extent(world.bodies[object], object0).first;
  const double half_height = object0.translation().z() - table_top;
  auto link_poses = [&] {
    std::vector<Pose> poses;
    for (size_t i = 0; i < robot.links.size(); ++i) poses.push_back(replay.body_pose(robot.links[i].name) * anchor[i]);
    return poses;
  };
  auto ee_of = [&](const std::vector<Pose>& links) {
    for (size_t i = 0; i < robot.links.size(); ++i)
      if (robot.links[i].name == robot.ee_link) return links[i];
    return Pose::Identity();
  };
  TrackerThresholds thresholds;
  thresholds.d_place = o.episode.d_place;
  thresholds.lift_height = o.episode.lift_height;
  TrackerStart start;
  start.object_position = object0.translation();
  start.ee_object_distance = (ee_of(link_poses()).translation() - object0.translation()).norm();
  start.object_half_height = half_height;
  start.fingers = probe.finger_count();
  start.max_opening = kin.max_opening();
  EpisodeTracker tracker(thresholds, ProgressWeights{}, start);
  // A task without a container: one the tracker never reaches, so its label ends at Lift's share.
  const Vec3 nowhere = object0.translation() + Vec3(0, 0, 100.0);

  EpisodeResult& ep = out.episode;
  EpisodeRecord& rec = ep.record;
  rec.instruction = names.instruction;
  rec.failure_mode = "success";
  rec.source = o.source;
  rec.seed = fnv1a64(fs::path(file).filename().string() + "/" + demo.name) >> 11;  // 53 bits, as derive_seed's
  rec.frame_dt = demo.states.rows() > 1 ? demo.states(1, 0) - demo.states(0, 0) : 0.05;
  rec.object_initial_pose = object0;
  rec.container_pose = container >= 0 ? world.bodies[static_cast<size_t>(container)].pose : translation(nowhere);
  rec.container_centre = names.container_centre;
  rec.table_height = table_top;
  rec.object_half_height = half_height;
  ep.scene.bodies = world.bodies;
  ep.scene.target = names.object;
  ep.scene.container = names.container;
  ep.scene.target_kind = names.object;
  ep.scene.container_kind = names.container;
  ep.scene.instruction = names.instruction;
  ep.scene.table_height = table_top;
  ep.scene.object_half_height = half_height;
  const std::vector<CameraSpec> cameras = o.renderer != nullptr && o.cameras ? o.cameras(robot) : std::vector<CameraSpec>{};
  ep.scene.cameras = cameras;
  if (o.renderer != nullptr) {
    if (Status s = o.renderer->build(world, cameras); !s) throw ConfigError(what + ": the renderer refused its scene: " + s.message());
    for (size_t c = 0; c < cameras.size(); ++c) {
      ep.camera_names.push_back(cameras[c].name);
      ep.camera_intrinsics.push_back(o.renderer->intrinsics(static_cast<int>(c)));
    }
    ep.images.resize(cameras.size());
    ep.camera_poses.resize(cameras.size());
  }

  TaskOutcome outcome;
  bool closed_before = false, releasing = false;
  const Eigen::Index T = demo.states.rows();
  for (Eigen::Index t = 0; t < T; ++t) {
    replay.set_state(demo.states.row(t).transpose());
    const std::vector<Pose> links = link_poses();
    const Pose ee = ee_of(links);
    const Pose obj = replay.body_pose(names.object);
    const std::vector<Contact> contacts = replay.contacts();
    const ContactFacts facts = probe.read(contacts);
    double opening = 0;
    for (size_t f = 0; f < robot.finger_joints.size(); ++f) opening += finger_sign[f] * replay.joint_position(robot.finger_joints[f]);
    const bool close = demo.actions(t, demo.actions.cols() - 1) >= 0;
    if (closed_before && !close && tracker.lifted()) releasing = true;  // the hand opened on the lifted object
    closed_before = close;
    StateSample s;
    s.time = demo.states(t, 0);
    s.ee_position = ee.translation();
    s.ee_orientation = Quat(ee.rotation());
    s.object_position = obj.translation();
    s.container_position = container >= 0 ? world.bodies[static_cast<size_t>(container)].pose * names.container_centre : nowhere;
    s.gripper_opening = opening;
    s.gripper_command = close ? 0.0 : kin.max_opening();
    s.finger_contacts = facts.finger_contacts();
    s.object_on_table = facts.object_on_table;
    s.colliding = facts.colliding();
    if (s.colliding && !tracker.in_collision()) s.collision_detail = probe.collision_text(contacts);
    s.releasing = releasing;
    tracker.update(s, [&](const char* type, const std::string& detail) {
      rec.events.add(Event{type, static_cast<int>(t), s.time, detail});
    });
    outcome.update(tracker, s, object0.translation().z());
    FrameRecord fr;
    fr.time = s.time;
    fr.phase = tracker.phase();
    fr.progress = tracker.progress();
    fr.reward = std::round(std::clamp(tracker.progress(), 0.0, 1.0) * 1000.0) / 1000.0;
    fr.joint_positions.resize(static_cast<Eigen::Index>(robot.arm_joints.size()));
    fr.joint_velocities.resize(fr.joint_positions.size());
    for (size_t i = 0; i < robot.arm_joints.size(); ++i) {
      const int j = mj_name2id(m, mjOBJ_JOINT, robot.arm_joints[i].c_str());
      fr.joint_positions[static_cast<Eigen::Index>(i)] = replay.joint_position(robot.arm_joints[i]);
      fr.joint_velocities[static_cast<Eigen::Index>(i)] = demo.states(t, 1 + m->nq + m->jnt_dofadr[j]);
    }
    fr.ee_pose = ee;
    fr.object_pose = obj;
    fr.gripper_opening = opening;
    fr.gripper_object_contact = s.finger_contacts > 0;
    fr.object_table_contact = s.object_on_table;
    fr.robot_scene_contact = facts.robot_scene;
    rec.frames.push_back(fr);
    std::vector<Pose> bodies;
    for (size_t b = 0; b < world.bodies.size(); ++b) bodies.push_back(b == static_cast<size_t>(object) ? obj : world.bodies[b].pose);
    out.links.push_back(links);
    out.bodies.push_back(bodies);
    out.trackers.push_back(tracker);
    if (o.renderer != nullptr) {
      for (size_t c = 0; c < cameras.size(); ++c) {
        Image image;
        if (Status st = o.renderer->render(links, bodies, static_cast<int>(c), image, nullptr); !st)
          throw ConfigError(what + ": camera " + cameras[c].name + " could not render frame " + std::to_string(t) + ": " +
                            st.message());
        ep.images[c].push_back(std::move(image));
        ep.camera_poses[c].push_back(o.renderer->camera_pose(static_cast<int>(c)));
      }
    }
  }
  // The joint command after each frame: the next frame's joints, and the gripper commanded.
  for (size_t t = 0; t < rec.frames.size(); ++t) {
    const FrameRecord& next = rec.frames[std::min(t + 1, rec.frames.size() - 1)];
    VecX a(next.joint_positions.size() + 1);
    a << next.joint_positions, demo.actions(static_cast<Eigen::Index>(t), demo.actions.cols() - 1) >= 0 ? 0.0 : kin.max_opening();
    rec.frames[t].action = a;
  }
  ep.source_actions = demo.actions;
  ep.source_actions_info = o.actions_info;
  out.success = container >= 0 ? outcome.placed : outcome.lift;
  ep.notes = {{"contact", outcome.contact ? 1.0 : 0.0}, {"grasp", outcome.grasp ? 1.0 : 0.0},
              {"lift", outcome.lift ? 1.0 : 0.0}, {"placed", outcome.placed ? 1.0 : 0.0}};
  ep.accepted = true;
  out.world = std::move(world);
  return out;
}

}  // namespace densereward
