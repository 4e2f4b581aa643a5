#include "core/episode/episode_runner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <optional>
#include <random>
#include <set>

#include "core/common/stopwatch.h"
#include "core/episode/arm_session.h"
#include "core/episode/plausibility.h"
#include "core/scene/body_extent.h"
#include "core/scene/image_region.h"
#include "core/planning/collision_scene.h"

namespace densereward {
namespace {

using Clock = SteadyClock;

// A rejection: a stable key (EpisodeResult::reject_reason) and its numbers, if any.
using Reject = AttemptRejected;

// Top surface height of a static body (container) above its origin, from its geometry.
double top_of(const BodySpec& b) {
  double top = 0;
  for (const Geometry& g : b.geoms) {
    double half = 0;
    switch (g.type) {
      case Geometry::Type::kBox: half = g.size.z() / 2; break;
      case Geometry::Type::kSphere: half = g.size.x(); break;
      default: half = g.size.y() / 2; break;
    }
    top = std::max(top, g.origin.translation().z() + half);
  }
  return top;
}

class Episode {
 public:
  Episode(const WorldFactory& f, const EpisodeOptions& o, EpisodePlugins& p, std::uint64_t seed,
          const std::string& mode, EpisodeResult& out, const EpisodeStart* from)
      : f_(f), o_(o), p_(p), seed_(seed), out_(out), from_(from), rng_(seed ^ 0x5eedULL), session_(f, o, *p.physics) {
    out_.record.failure_mode = mode;
    out_.record.seed = seed;
  }

  // What the attempt leaves however it ended: the scene drawn and the session's times.
  void collect() {
    if (out_.scene.target.empty()) out_.scene = session_.scene();
    if (out_.record.instruction.empty()) out_.record.instruction = session_.scene().instruction;
    const SessionTimes& t = session_.times();
    out_.times.scene += t.scene;
    out_.times.physics += t.physics;
    out_.times.ik += t.ik;
    out_.times.labelling += t.sampling;
    out_.times.steps += t.steps;
  }

  void run() {
    // The scene, built, settled and read at rest; the world's bodies where they settled.
    if (from_ != nullptr)
      session_.start(*from_, "the branch of " + from_->branch_of);
    else
      session_.start(seed_);
    out_.scene = session_.scene();
    out_.record.instruction = out_.scene.instruction;
    world_ = session_.world();
    object_ = session_.parts().object;
    container_ = session_.parts().container;
    table_ = session_.parts().table;
    ctx_.seed = seed_;
    ctx_.rng = &rng_;
    ctx_.control_dt = session_.control_dt();
    frame_every_ = session_.steps_per_frame();
    out_.record.frame_dt = frame_every_ * ctx_.control_dt;
    out_.record.source = from_ != nullptr ? from_->source : "";
    out_.record.table_height = out_.scene.table_height;
    out_.record.object_half_height = out_.scene.object_half_height;
    check_physics();
    out_.record.object_initial_pose = from_ != nullptr ? from_->object_initial_pose : object_pose();
    out_.record.container_pose = body_pose(container_);
    out_.record.container_centre = session_.parts().container_centre;
    out_.container_size = body_size(world_.bodies[static_cast<size_t>(container_)]);
    for (size_t i = 0; i < world_.bodies.size(); ++i) world_.bodies[i].pose = body_pose(static_cast<int>(i));
    ctx_.object_size = body_size(world_.bodies[static_cast<size_t>(object_)]);
    ctx_.object_half_height = out_.scene.object_half_height;
    ctx_.container_size = out_.container_size;
    ctx_.gripper = f_.gripper();

    std::vector<CameraSpec> cams = out_.scene.cameras;
    for (const auto& c : cams) out_.camera_names.push_back(c.name);
    const size_t dataset_cams = cams.size();
    for (const CameraSpec& c : grasp_cameras()) cams.push_back(c);
    const auto t0 = Clock::now();
    // No camera at all (an imported demo's branch labelled without images): nothing to draw.
    if (!cams.empty())
      if (Status s = p_.renderer->build(world_, cams); !s) throw Reject(std::string(kRendererBuildFailed) + s.message());
    out_.images.assign(dataset_cams, {});
    check_in_view(dataset_cams);
    out_.times.rendering += seconds_since(t0);

    if (p_.mode->drives_arm()) {
      drive();
      return;
    }
    p_.mode->on_episode_start(ctx_);
    honour_rejection("on_episode_start");
    const std::vector<GraspCandidate> candidates = sample_grasps(static_cast<int>(dataset_cams));
    if (candidates.empty()) throw Reject("no grasp");

    scene_ = std::make_unique<CollisionScene>(f_.kinematics(), world_.bodies, o_.collision_padding);
    choose_grasp(candidates);

    begin_record();
    std::vector<Segment> segments{Segment::kApproach, Segment::kDescend, Segment::kClose, Segment::kLift,
                                  Segment::kTransport, Segment::kRelease};
    if (o_.return_home) segments.push_back(Segment::kReturn);
    for (Segment s : segments) {
      if (end_) break;
      run_segment(s);
    }
    // After an early end the scene is shown for a second: the failure's consequence is recorded.
    hold(end_ ? 1.0 : 0.5);
    if (frames().back().time < now()) capture();
    label();
  }

 private:
  std::vector<FrameRecord>& frames() { return out_.record.frames; }
  double now() const { return session_.time(); }
  // The state as last read (ArmSession::read).
  const ArmReading& reading() const { return session_.reading(); }
  const Pose& object_pose() const { return reading().object; }
  const Pose& ee_pose() const { return reading().ee; }
  const ContactFacts& facts() const { return reading().facts; }
  const Pose& body_pose(int i) const { return reading().bodies[static_cast<size_t>(i)]; }
  const VecX& q_cmd() const { return session_.target(); }

  // ---- state and contacts ----------------------------------------------------------------
  // The object's physics, from its geometry and motion (core/episode/plausibility.h): through the
  // table (its highest point below the top while over it: an engine fault, never data; falling
  // off the table's edge is not), into it, or moving as nothing in the scene could move it.
  void check_physics() {
    const ContactFacts& f = facts();
    double penetration = f.object_penetration;
    if (table_ >= 0) {
      const BodySpec& t = world_.bodies[static_cast<size_t>(table_)];
      const Vec3 p = object_pose().translation();
      for (const Geometry& g : t.geoms) {
        if (g.type != Geometry::Type::kBox) continue;
        const Vec3 local = (t.pose * g.origin).inverse() * p;
        if (std::abs(local.x()) >= 0.5 * g.size.x() - 0.01 || std::abs(local.y()) >= 0.5 * g.size.y() - 0.01) continue;
        const auto [lowest, highest] = z_extent(world_.bodies[static_cast<size_t>(object_)], object_pose());
        const double top = out_.scene.table_height;
        if (highest < top - 0.01)
          throw Reject(implausible::kTunnelled, "its highest point " + std::to_string(top - highest) + " m below the top");
        penetration = std::max(penetration, top - lowest);  // sunk into the table top
      }
    }
    if (auto bad = plausibility_.sample(now(), object_pose(), f.finger_contacts() > 0 || f.arm_object, penetration))
      throw Reject(bad->key, bad->detail);
  }

  void read_state() {
    session_.read();
    check_physics();
  }

  // A world camera whose drawn pose or field of view leaves the object outside its image (or
  // within the scene's view margin of its border) would record an episode that shows nothing.
  void check_in_view(size_t cameras) {
    for (size_t c = 0; c < cameras; ++c) {
      const CameraSpec& spec = out_.scene.cameras[c];
      if (spec.mount != "world") continue;
      Image scratch;
      ++out_.times.renders;
      if (Status s = p_.renderer->render(reading().links, reading().bodies, static_cast<int>(c), scratch, nullptr); !s)
        throw Reject("renderer: " + s.message());
      const CameraIntrinsics k = p_.renderer->intrinsics(static_cast<int>(c));
      const std::optional<Eigen::Vector2d> at =
          project_point(k, p_.renderer->camera_pose(static_cast<int>(c)), object_pose().translation());
      const double u = at ? at->x() : -1, v = at ? at->y() : -1;
      const double mu = out_.scene.view_margin * k.width, mv = out_.scene.view_margin * k.height;
      if (!at || u < mu || u > k.width - 1 - mu || v < mv || v > k.height - 1 - mv) {
        char detail[200];
        std::snprintf(detail, sizeof(detail), "camera %s: the object's centre is at (%.0f, %.0f) px of %d x %d%s",
                      spec.name.c_str(), u, v, k.width, k.height, at ? "" : " (behind the camera)");
        throw Reject("object out of view", detail);
      }
    }
  }

  // ---- grasping ----------------------------------------------------------------------------
  std::vector<CameraSpec> grasp_cameras() const {
    std::vector<CameraSpec> out;
    const Vec3 target = object_pose().translation();
    for (int i = 0; i < o_.grasp_views; ++i) {
      CameraSpec c;
      c.name = "__grasp" + std::to_string(i);
      c.width = c.height = o_.grasp_view_size;
      c.fovy_deg = 45;
      const double az = 2 * M_PI * i / o_.grasp_views + 0.3;
      c.position = target + 0.45 * Vec3(std::cos(az) * 0.64, std::sin(az) * 0.64, 0.77);
      c.target = target;
      out.push_back(c);
    }
    return out;
  }

  std::vector<GraspCandidate> sample_grasps(int first_view) {
    auto t0 = Clock::now();
    GraspRequest req;
    req.table_height = out_.scene.table_height;
    req.seed = seed_ ^ 0x9a5bULL;
    req.gripper.max_opening = f_.kinematics().max_opening();
    std::vector<Image> rgb(static_cast<size_t>(o_.grasp_views));
    std::vector<DepthImage> depth(rgb.size()), hidden(rgb.size());
    std::vector<std::vector<std::uint8_t>> masks(rgb.size());
    std::vector<Pose> bodies_hidden = reading().bodies;
    bodies_hidden[static_cast<size_t>(object_)].translation() += Vec3(0, 0, -50);
    for (int i = 0; i < o_.grasp_views; ++i) {
      const int cam = first_view + i;
      Image scratch;
      out_.times.renders += 2;
      if (!p_.renderer->render(reading().links, reading().bodies, cam, rgb[i], &depth[i]) ||
          !p_.renderer->render(reading().links, bodies_hidden, cam, scratch, &hidden[i]))
        throw Reject("renderer failed on a grasp view");
      // The target's pixels: where removing it changes the depth.
      masks[i].resize(depth[i].metres.size());
      for (size_t k = 0; k < masks[i].size(); ++k)
        masks[i][k] = hidden[i].metres[k] - depth[i].metres[k] > 0.002f ? 1 : 0;
      RgbdView v;
      v.rgb = rgb[i].view();
      v.depth = depth[i].metres.data();
      v.target_mask = masks[i].data();
      v.intrinsics = p_.renderer->intrinsics(cam);
      v.camera_pose = p_.renderer->camera_pose(cam);
      req.views.push_back(v);
    }
    out_.times.rendering += seconds_since(t0);
    t0 = Clock::now();
    Result<std::vector<GraspCandidate>> r = p_.grasp->sample(req);
    out_.times.grasp += seconds_since(t0);
    if (!r) {
      const std::string& why = r.message();
      if (why.rfind(GraspSampler::kNoGrasp, 0) == 0) throw Reject("no grasp", why.substr(std::strlen(GraspSampler::kNoGrasp)));
      throw Reject("grasp sampler: " + why);
    }
    return *r;
  }

  // First candidate whose pre-grasp and grasp configurations exist and are free.
  void choose_grasp(const std::vector<GraspCandidate>& candidates) {
    const auto t0 = Clock::now();
    int tried = 0;
    const std::string& obj = world_.bodies[static_cast<size_t>(object_)].name;
    for (GraspCandidate c : candidates) {
      if (tried++ >= o_.max_candidates_tried) break;
      p_.mode->on_grasp_selected(ctx_, c);
      honour_rejection("on_grasp_selected");
      Pose pre = c.pose;
      pre.translation() -= o_.pregrasp_distance * c.pose.linear().col(2);
      const auto qpre = f_.kinematics().solve_ik(pre, world_.robot.home);
      if (!qpre.ok) continue;
      const auto qgrasp = f_.kinematics().solve_ik(c.pose, qpre.q);
      if (!qgrasp.ok) continue;
      scene_->set_ignored({});
      scene_->set_gripper_opening(f_.kinematics().max_opening());
      if (!scene_->is_valid(qpre.q, true)) continue;
      scene_->set_ignored({obj});
      if (!scene_->is_valid(qgrasp.q, true)) continue;
      q_pregrasp_ = qpre.q;
      q_grasp_ = qgrasp.q;
      out_.times.ik += seconds_since(t0);
      return;
    }
    out_.times.ik += seconds_since(t0);
    throw Reject("no feasible grasp");
  }

  // ---- segments ----------------------------------------------------------------------------
  void run_segment(Segment s) {
    ctx_.segment = s;
    session_.set_returning(o_.return_home && s == Segment::kReturn);
    const std::string& obj = world_.bodies[static_cast<size_t>(object_)].name;
    // The planning scene sees the bodies where they are now.
    for (size_t i = 0; i < world_.bodies.size(); ++i)
      if (world_.bodies[i].dynamic) scene_->set_body_pose(world_.bodies[i].name, reading().bodies[i]);
    for (int attempt = 0; attempt < 3 && !end_; ++attempt) {
      if (attempt > 0) back_off();
      replan_ = false;
      switch (s) {
        case Segment::kClose:
          close_gripper();
          return;
        case Segment::kApproach:
          scene_->set_ignored({});
          scene_->set_gripper_opening(session_.opening());
          execute(plan(s, q_cmd(), q_pregrasp_, false));
          break;
        case Segment::kDescend:
          scene_->set_ignored({obj});
          execute(plan(s, q_cmd(), q_grasp_, true));
          break;
        case Segment::kLift: {
          scene_->set_ignored({obj});
          Pose up = f_.kinematics().ee_pose(q_cmd());
          up.translation().z() += o_.lift_height;
          execute(plan(s, q_cmd(), ik(up, q_cmd()), true));
          break;
        }
        case Segment::kTransport: {
          scene_->set_ignored({});
          scene_->attach(obj, reading().robot.arm_positions);
          const Pose c = body_pose(container_);
          const Vec3 centre = c * session_.parts().container_centre;  // over the container's region, wherever its origin lies
          const double bottom_below_tcp = ee_pose().translation().z() - lowest_object_point();
          Pose above = f_.kinematics().ee_pose(q_cmd());
          above.translation().x() = centre.x();
          above.translation().y() = centre.y();
          above.translation().z() = c.translation().z() + top_of(world_.bodies[static_cast<size_t>(container_)]) +
                                    o_.transport_clearance + bottom_below_tcp;
          execute(plan(s, q_cmd(), reach(above, q_cmd()), false));
          break;
        }
        case Segment::kRelease: {
          scene_->set_ignored({obj, world_.bodies[static_cast<size_t>(container_)].name});
          const Pose c = body_pose(container_);
          const double bottom_below_tcp = ee_pose().translation().z() - lowest_object_point();
          Pose down = f_.kinematics().ee_pose(q_cmd());
          down.translation().z() = c.translation().z() + top_of(world_.bodies[static_cast<size_t>(container_)]) +
                                   0.01 + bottom_below_tcp;
          down.translation().z() = std::min(down.translation().z(), f_.kinematics().ee_pose(q_cmd()).translation().z());
          execute(plan(s, q_cmd(), reach(down, q_cmd()), true));
          if (!replan_ && !end_) {
            session_.set_releasing(true);
            session_.set_opening(f_.kinematics().max_opening());
            hold(0.5);
            scene_->detach();
          }
          break;
        }
        case Segment::kReturn: {
          scene_->set_ignored({obj});
          Pose up = f_.kinematics().ee_pose(q_cmd());
          up.translation().z() += 0.08;
          execute(plan(s, q_cmd(), ik(up, q_cmd()), true));
          scene_->set_ignored({});
          execute(plan(s, q_cmd(), world_.robot.home, false));
          break;
        }
      }
      if (!replan_) {
        if (attempt > 0) add_event(events::kRecovered, segment_name(s));
        return;
      }
      add_event(events::kReplan, segment_name(s));
    }
    if (replan_) throw Reject("replanning did not clear the " + std::string(segment_name(s)));
  }

  // ---- a mode that drives the arm -----------------------------------------------------------
  // The mode's actions from the home pose, executed like MPC's candidates; then the scene is held
  // for half a second, as after a pick-and-place.
  void drive() {
    scene_ = std::make_unique<CollisionScene>(f_.kinematics(), world_.bodies, o_.collision_padding);
    sync_context();
    p_.mode->on_episode_start(ctx_);
    honour_rejection("on_episode_start");
    begin_record();
    while (!end_) {
      sync_context();
      const std::optional<ArmAction> a = p_.mode->next_action(ctx_);
      honour_rejection("next_action");
      if (!a) break;
      act(*a);
    }
    hold(0.5);
    if (frames().back().time < now()) capture();
    label();
  }

  void act(const ArmAction& a) {
    if (!(a.duration > 0) || !std::isfinite(a.duration) || !a.translation.allFinite())
      throw Reject("the failure mode's action is not finite or has no duration");
    const ArmMotion m = session_.motion(a);
    session_.begin(m);
    for (int k = 1; k <= m.steps && !replan_; ++k) {
      const JointCommand c = m.at(k);
      control_step(c.positions, c.velocities);
    }
    session_.finish(m);
  }

  // Before a replan: lift the hand 5 cm straight up from where it is, whatever it touches.
  void back_off() {
    session_.set_target(reading().robot.arm_positions);
    Pose up = f_.kinematics().ee_pose(reading().robot.arm_positions);
    up.translation().z() += 0.05;
    PlanRequest r;
    r.start = reading().robot.arm_positions;
    r.goal = ik(up, reading().robot.arm_positions);
    r.cartesian_line = true;
    r.avoid_collisions = false;
    r.max_velocity = f_.kinematics().velocity_limits();
    const auto t0 = Clock::now();
    Result<Trajectory> t = p_.planner->plan(*scene_, r);
    out_.times.planning += seconds_since(t0);
    if (!t) throw Reject("no plan to back off after a collision: " + t.message());
    replan_ = false;
    execute(*t);
  }

  VecX ik(const Pose& target, const VecX& seed) {
    const auto t0 = Clock::now();
    const auto r = f_.kinematics().solve_ik(target, seed);
    out_.times.ik += seconds_since(t0);
    if (!r.ok) {
      char at[96];
      const Vec3& p = target.translation();
      std::snprintf(at, sizeof(at), "the TCP at (%.3f, %.3f, %.3f) m", p.x(), p.y(), p.z());
      throw Reject("no IK for the " + std::string(segment_name(ctx_.segment)) + " target", at);
    }
    return r.q;
  }

  // IK of a Transport or Release target; one out of reach with the hand's orientation kept (a
  // container at the edge of the arm's reach, as robosuite's PickPlace bin is) is tried again with the hand
  // tilted, its approach axis leaning outward from the robot's base (which brings the wrist nearer
  // the base) or inward, by 10 to 40 degrees, the smallest tilt first. A target within reach is
  // solved as it was, so generated scenes are unchanged.
  VecX reach(const Pose& target, const VecX& seed) {
    const auto t0 = Clock::now();
    auto r = f_.kinematics().solve_ik(target, seed);
    Vec3 out = target.translation() - world_.robot.base_pose.translation();
    out.z() = 0;
    if (!r.ok && out.norm() > 1e-6) {
      const Vec3 axis = Vec3::UnitZ().cross(out.normalized());
      for (int deg = 10; deg <= 40 && !r.ok; deg += 10)
        for (double sign : {-1.0, 1.0}) {
          Pose tilted = target;
          tilted.linear() = Eigen::AngleAxisd(sign * deg * M_PI / 180, axis).toRotationMatrix() * target.linear();
          r = f_.kinematics().solve_ik(tilted, seed);
          if (r.ok) break;
        }
    }
    out_.times.ik += seconds_since(t0);
    return r.ok ? r.q : ik(target, seed);  // none: rejected as out of reach, with the target
  }

  Trajectory plan(Segment s, const VecX& from, const VecX& to, bool line) {
    PlanRequest r;
    r.start = from;
    r.goal = to;
    r.cartesian_line = line;
    r.seed = seed_ * 31 + static_cast<std::uint64_t>(s) + 1;
    r.max_velocity = f_.kinematics().velocity_limits();
    sync_context();
    p_.mode->on_plan_request(ctx_, s, r);
    honour_rejection("on_plan_request");
    const auto t0 = Clock::now();
    Result<Trajectory> t = p_.planner->plan(*scene_, r);
    const double dt = seconds_since(t0);
    out_.times.planning += dt;
    out_.times.plan_seconds.push_back(dt);
    ++out_.times.plans;
    if (!t) {
      std::string why = t.message();
      if (!scene_->is_valid(to, r.avoid_collisions)) why += " (" + scene_->first_collision(to) + ")";
      throw Reject("no plan for " + std::string(segment_name(s)) + ": " + why);
    }
    return *t;
  }

  void execute(const Trajectory& t) {
    follow(t);
    if (!replan_ && !end_) hold(0.1);
  }

  // The trajectory's positions and velocities, interpolated at every control step.
  void follow(const Trajectory& t) {
    const double start = now();
    size_t k = 0;
    const double end = t.duration();
    for (double tt = 0; tt <= end + 1e-9 && !replan_; tt = now() - start) {
      while (k + 1 < t.times.size() && t.times[k + 1] <= tt) ++k;
      VecX q = t.positions[k], v = t.velocities[k];
      if (k + 1 < t.times.size()) {
        const double f = (tt - t.times[k]) / (t.times[k + 1] - t.times[k]);
        q = t.positions[k] + f * (t.positions[k + 1] - t.positions[k]);
        v = t.velocities[k] + f * (t.velocities[k + 1] - t.velocities[k]);
      }
      control_step(q, v);
    }
  }

  void close_gripper() {
    if (end_) return;
    session_.set_opening(0.0);
    hold(o_.close_time);
    read_state();
    if (facts().finger_contacts() < 2)  // both fingers must touch the object once the gripper has closed
      add_event(events::kMissedGrasp, "gripper closed to " + std::to_string(reading().robot.gripper_opening) + " m");
  }

  // The commanded state held for `duration`, every control step recorded.
  void hold(double duration) {
    const double end = now() + duration;
    while (now() < end - 1e-9) control_step(q_cmd(), VecX::Zero(q_cmd().size()));
  }

  void step() {
    session_.step();
    if (now() > o_.max_duration) throw Reject("episode too long");
  }

  void control_step(const VecX& q, const VecX& v) {
    if (steps_ % frame_every_ == 0 && steps_ > 0) capture();
    JointCommand cmd{q, v, session_.opening()};
    sync_context();
    p_.mode->on_control(ctx_, cmd);
    honour_rejection("on_control");
    if (!cmd.positions.allFinite() || !cmd.velocities.allFinite() || !std::isfinite(cmd.gripper_opening))
      throw Reject("physics fault: a joint command is not finite (after the failure mode's on_control)");
    session_.set_target(cmd.positions);
    if (!frames().empty() && frames().back().action.size() == 0) {
      VecX a(q_cmd().size() + 1);
      a << q_cmd(), cmd.gripper_opening;
      frames().back().action = a;
    }
    session_.command(cmd);
    step();
    ++steps_;
    read_state();
    session_.track([this](const char* type, const std::string& detail) { add_event(type, detail); });
  }

  void sync_context() {
    ctx_.time = now();
    ctx_.phase = session_.tracker().phase();
    ctx_.ee_pose = ee_pose();
    ctx_.object_pose = object_pose();
    ctx_.joint_positions = reading().robot.arm_positions;
    ctx_.gripper_opening = reading().robot.gripper_opening;
    ctx_.table_height = out_.scene.table_height;
    ctx_.container_pose = body_pose(container_);
    ctx_.container_centre = session_.parts().container_centre;
    ctx_.scene = scene_.get();
  }

  // The target's lowest point, from its resting offset (objects are carried upright).
  double lowest_object_point() const {
    return object_pose().translation().z() - out_.scene.object_half_height;
  }

  // A hook that called ctx.reject() ends the attempt with its reason.
  void honour_rejection(const char* hook) const {
    if (!ctx_.rejected) return;
    if (ctx_.rejection.empty())
      throw Reject("a failure mode ended an attempt without a reason",
                   "failure mode '" + out_.record.failure_mode + "' called EpisodeContext::reject(\"\") in " + hook);
    throw Reject(ctx_.rejection);
  }

  // ---- events, phases, progress ------------------------------------------------------------
  // Frame 0, or, for an episode from a given state, that state's frames and events: the first
  // simulated frame follows them a frame interval later.
  void begin_record() {
    if (from_ == nullptr) {
      capture();
      return;
    }
    if (from_->frames.empty() || from_->links.size() != from_->frames.size() || from_->bodies.size() != from_->frames.size())
      throw RunError("the start of " + from_->branch_of + " has no frames, or not their poses");
    frames() = from_->frames;
    frames().back().action.resize(0);  // the branch's first command
    out_.branch_of = from_->branch_of;
    out_.branch_frame = frame_index() - 1;
    frame_links_ = from_->links;
    frame_bodies_ = from_->bodies;
    for (const Event& e : from_->events.all()) out_.record.events.add(e);
  }

  int frame_index() const { return static_cast<int>(out_.record.frames.size()); }

  void add_event(const char* type, const std::string& detail) {
    Event e{type, frame_index(), now(), detail};
    out_.record.events.add(e);
    sync_context();
    const Reaction r = p_.mode->on_event(ctx_, e);
    honour_rejection("on_event");
    if (r == Reaction::kReplan) replan_ = true;
    if (r == Reaction::kEnd) end_ = true;
  }

  void capture() {
    const auto t0 = Clock::now();
    FrameRecord f;
    f.time = now();
    f.phase = session_.tracker().phase();
    f.progress = session_.tracker().progress();
    f.joint_positions = reading().robot.arm_positions;
    f.joint_velocities = reading().robot.arm_velocities;
    f.ee_pose = ee_pose();
    f.object_pose = object_pose();
    f.gripper_opening = reading().robot.gripper_opening;
    f.gripper_object_contact = facts().finger_contacts() > 0;
    f.object_table_contact = facts().object_on_table;
    f.robot_scene_contact = facts().robot_scene;
    frames().push_back(std::move(f));
    // Images are a pure function of the poses: keep the poses now and render only episodes that
    // pass the validity check.
    frame_links_.push_back(reading().links);
    frame_bodies_.push_back(reading().bodies);
    out_.times.labelling += seconds_since(t0);
  }

  void render_frames() {
    const auto t0 = Clock::now();
    out_.camera_intrinsics.clear();
    out_.camera_poses.assign(out_.images.size(), {});
    for (size_t c = 0; c < out_.images.size(); ++c) {
      out_.images[c].reserve(frame_links_.size());
      out_.camera_intrinsics.push_back(p_.renderer->intrinsics(static_cast<int>(c)));
      for (size_t t = 0; t < frame_links_.size(); ++t) {
        Image img;
        ++out_.times.renders;
        if (Status s = p_.renderer->render(frame_links_[t], frame_bodies_[t], static_cast<int>(c), img, nullptr); !s)
          throw Reject("renderer: " + s.message());
        out_.images[c].push_back(std::move(img));
        out_.camera_poses[c].push_back(p_.renderer->camera_pose(static_cast<int>(c)));
      }
    }
    out_.times.rendering += seconds_since(t0);
  }

  void label() {
    const auto t0 = Clock::now();
    if (!frames().empty() && frames().back().action.size() == 0) {
      VecX a(q_cmd().size() + 1);
      a << q_cmd(), session_.opening();
      frames().back().action = a;
    }
    // Events detected after the last frame point at it.
    const int last = static_cast<int>(frames().size()) - 1;
    EventLog clamped;
    for (Event e : out_.record.events.all()) {
      e.frame = std::min(e.frame, last);
      clamped.add(e);
    }
    out_.record.events = clamped;
    completed_ = session_.tracker().in_container(session_.sample()) && session_.tracker().released();
    out_.notes = ctx_.notes;
    const Verdict v = p_.mode->validate(out_.record);
    out_.accepted = v.accepted;
    out_.reject_reason = v.reason;
    if (!v.accepted) {
      out_.times.labelling += seconds_since(t0);
      return;
    }
    const CurveRequest req = p_.mode->curve(out_.record);
    RewardCurve* curve = p_.curve;
    if (curve == nullptr) throw Reject("no reward curve for mode " + out_.record.failure_mode);
    std::vector<double> progress;
    for (const FrameRecord& f : frames()) progress.push_back(f.progress);
    CurveInput in;
    in.progress = progress;
    in.events = &out_.record.events;
    in.anchors = req.anchors;
    out_.curve_anchors = req.anchors;
    in.values = req.values;
    in.frame_dt = out_.record.frame_dt;
    in.task_completed = completed_;
    Result<std::vector<double>> labels = curve->label(in);
    if (!labels) throw Reject("reward curve: " + labels.message());
    if (labels->size() != frames().size()) throw Reject("reward curve returned the wrong number of labels");
    for (size_t i = 0; i < frames().size(); ++i)
      frames()[i].reward = std::round(std::clamp((*labels)[i], 0.0, 1.0) * 1000.0) / 1000.0;
    out_.times.labelling += seconds_since(t0);
    render_frames();
  }

  const WorldFactory& f_;
  const EpisodeOptions& o_;
  EpisodePlugins& p_;
  std::uint64_t seed_;
  EpisodeResult& out_;
  const EpisodeStart* from_;
  std::mt19937_64 rng_;
  ArmSession session_;
  EpisodeContext ctx_;
  WorldSpec world_;  // the session's, its bodies where they settled
  std::unique_ptr<CollisionScene> scene_;
  int object_ = -1, container_ = -1, table_ = -1;
  int frame_every_ = 5;
  long steps_ = 0;
  VecX q_pregrasp_, q_grasp_;
  std::vector<std::vector<Pose>> frame_links_, frame_bodies_;  // per labelled frame
  PlausibilityCheck plausibility_{o_.plausibility};
  bool replan_ = false, completed_ = false, end_ = false;
};

}  // namespace

EpisodeResult EpisodeRunner::run(std::uint64_t seed, const std::string& mode_name, EpisodePlugins& plugins,
                                 const EpisodeStart* from) const {
  EpisodeResult out;
  Episode e(factory_, o_, plugins, seed, mode_name, out, from);
  try {
    e.run();
  } catch (const Reject& r) {
    out.accepted = false;
    out.reject_reason = r.reason;
    out.reject_detail = r.detail;
  }
  e.collect();
  return out;
}

}  // namespace densereward
