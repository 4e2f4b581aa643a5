#include "core/kinematics/robot_kinematics.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <sstream>

namespace densereward {

std::map<std::string, std::string> finger_parts(const RobotSpec& spec) {
  auto listed = [&](const std::string& name) {
    return std::find(spec.finger_joints.begin(), spec.finger_joints.end(), name) != spec.finger_joints.end();
  };
  std::map<std::string, std::string> parts;
  // Joints come in tree order, so a welded link's parent is assigned before it.
  for (const JointSpec& j : spec.joints) {
    if (listed(j.name) || (!j.mimic_joint.empty() && listed(j.mimic_joint)))
      parts[j.child] = j.child;
    else if (auto it = parts.find(j.parent); it != parts.end() && j.type == JointSpec::Type::kFixed)
      parts[j.child] = it->second;
  }
  return parts;
}

RobotKinematics::RobotKinematics(const RobotSpec& spec) : spec_(spec) {
  std::map<std::string, int> link_index;
  for (size_t i = 0; i < spec.links.size(); ++i) link_index[spec.links[i].name] = static_cast<int>(i);
  std::map<std::string, const JointSpec*> joint_by_name;
  for (const auto& j : spec.joints) joint_by_name[j.name] = &j;

  const int n = static_cast<int>(spec.arm_joints.size());
  lower_.resize(n);
  upper_.resize(n);
  velocity_.resize(n);
  std::map<std::string, int> arm_index;
  for (int i = 0; i < n; ++i) {
    const JointSpec& j = *joint_by_name.at(spec.arm_joints[i]);
    arm_index[j.name] = i;
    const bool continuous = j.type == JointSpec::Type::kContinuous;
    lower_[i] = continuous ? -M_PI : j.lower;
    upper_[i] = continuous ? M_PI : j.upper;
    velocity_[i] = j.velocity_limit > 0 ? j.velocity_limit : 1.0;
  }

  // The chain base -> ee, root first.
  std::vector<const JointSpec*> path;
  for (std::string link = spec.ee_link; link != spec.base_link;) {
    const JointSpec* parent = nullptr;
    for (const auto& j : spec.joints)
      if (j.child == link) parent = &j;
    if (parent == nullptr) break;  // the loader already refused robots without a path
    path.insert(path.begin(), parent);
    link = parent->parent;
  }
  for (const JointSpec* j : path) {
    ChainJoint c;
    c.origin = j->origin;
    c.axis = j->axis;
    c.prismatic = j->type == JointSpec::Type::kPrismatic;
    if (auto it = arm_index.find(j->name); it != arm_index.end()) c.q_index = it->second;
    chain_.push_back(c);
  }

  double finger_upper = 0.0;
  for (const auto& j : spec.joints) {
    TreeJoint t;
    t.parent_link = link_index.at(j.parent);
    t.child_link = link_index.at(j.child);
    t.origin = j.origin;
    t.axis = j.axis;
    t.type = j.type;
    auto is_finger = [&](const std::string& name) {
      return std::find(spec.finger_joints.begin(), spec.finger_joints.end(), name) !=
             spec.finger_joints.end();
    };
    if (auto it = arm_index.find(j.name); it != arm_index.end()) {
      t.arm_index = it->second;
    } else if (is_finger(j.name)) {
      t.finger = true;
      finger_upper = std::max(finger_upper, j.upper);
      ++finger_count_;
    } else if (!j.mimic_joint.empty() && is_finger(j.mimic_joint)) {
      t.finger = true;
      t.multiplier = j.mimic_multiplier;
      t.offset = j.mimic_offset;
    } else if (!j.mimic_joint.empty() && arm_index.count(j.mimic_joint)) {
      t.arm_index = arm_index.at(j.mimic_joint);
      t.multiplier = j.mimic_multiplier;
      t.offset = j.mimic_offset;
    }
    tree_.push_back(t);
  }
  // A finger joint listed once and a mimic twin still give an opening of twice the travel.
  int moving_fingers = 0;
  for (const TreeJoint& t : tree_) moving_fingers += t.finger ? 1 : 0;
  max_opening_ = finger_upper * std::max(moving_fingers, 1);
}

double RobotKinematics::finger_position(double opening) const {
  int moving = 0;
  for (const TreeJoint& t : tree_) moving += t.finger ? 1 : 0;
  return moving == 0 ? 0.0 : opening / moving;
}

Pose RobotKinematics::motion(const Vec3& axis, bool prismatic, double value) {
  Pose m = Pose::Identity();
  if (prismatic) m.translation() = axis * value;
  else m.linear() = Eigen::AngleAxisd(value, axis).toRotationMatrix();
  return m;
}

std::vector<Pose> RobotKinematics::link_poses(const VecX& q, double finger_position) const {
  std::vector<Pose> poses(spec_.links.size(), Pose::Identity());
  // The root is links[0] (tree order); joints come in tree order, so parents are known first.
  if (!poses.empty()) poses[0] = spec_.base_pose;
  for (const TreeJoint& t : tree_) {
    double v = 0.0;
    if (t.arm_index >= 0) v = t.multiplier * q[t.arm_index] + t.offset;
    else if (t.finger) v = t.multiplier * finger_position + t.offset;
    const bool moving = t.type == JointSpec::Type::kRevolute ||
                        t.type == JointSpec::Type::kContinuous ||
                        t.type == JointSpec::Type::kPrismatic;
    Pose m = moving ? motion(t.axis, t.type == JointSpec::Type::kPrismatic, v) : Pose::Identity();
    poses[t.child_link] = poses[t.parent_link] * t.origin * m;
  }
  return poses;
}

void RobotKinematics::ee_and_frames(const VecX& q, Pose& ee, std::vector<Pose>* frames) const {
  Pose T = spec_.base_pose;
  if (frames) frames->assign(static_cast<size_t>(dof()), Pose::Identity());
  for (const ChainJoint& c : chain_) {
    T = T * c.origin;
    if (c.q_index >= 0) {
      if (frames) (*frames)[c.q_index] = T;
      T = T * motion(c.axis, c.prismatic, q[c.q_index]);
    }
  }
  ee = T;
}

Pose RobotKinematics::ee_pose(const VecX& q) const {
  Pose ee;
  ee_and_frames(q, ee, nullptr);
  return ee;
}

Eigen::MatrixXd RobotKinematics::jacobian(const VecX& q) const {
  Pose ee;
  std::vector<Pose> frames;
  ee_and_frames(q, ee, &frames);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(6, dof());
  for (const ChainJoint& c : chain_) {
    if (c.q_index < 0) continue;
    const Pose& F = frames[c.q_index];
    const Vec3 z = F.linear() * c.axis;
    if (c.prismatic) {
      J.block<3, 1>(0, c.q_index) = z;
    } else {
      J.block<3, 1>(0, c.q_index) = z.cross(ee.translation() - F.translation());
      J.block<3, 1>(3, c.q_index) = z;
    }
  }
  return J;
}

RobotKinematics::IkResult RobotKinematics::solve_ik(const Pose& target, const VecX& seed_q,
                                                    const IkOptions& o) const {
  IkResult best;
  best.position_error = best.rotation_error = 1e9;
  std::mt19937_64 rng(o.seed);
  const int n = dof();
  const VecX mid = (lower_ + upper_) / 2;
  for (int attempt = 0; attempt <= o.restarts; ++attempt) {
    VecX q = seed_q.size() == n ? seed_q : mid;
    if (attempt > 0)
      for (int i = 0; i < n; ++i)
        q[i] = std::uniform_real_distribution<double>(lower_[i], upper_[i])(rng);
    q = q.cwiseMax(lower_).cwiseMin(upper_);
    const VecX rest = q;
    for (int it = 0; it < o.max_iterations; ++it) {
      const Pose T = ee_pose(q);
      Eigen::Matrix<double, 6, 1> e;
      e.head<3>() = target.translation() - T.translation();
      const Eigen::AngleAxisd err(target.linear() * T.linear().transpose());
      e.tail<3>() = err.axis() * err.angle();
      const double ep = e.head<3>().norm(), er = std::abs(err.angle());
      ++best.iterations;
      if (ep + 0.1 * er < best.position_error + 0.1 * best.rotation_error) {  // closest so far
        best.q = q;
        best.position_error = ep;
        best.rotation_error = er;
      }
      if (ep <= o.position_tolerance && er <= o.rotation_tolerance) {
        best.ok = true;
        return best;
      }
      const Eigen::MatrixXd J = jacobian(q);
      const Eigen::Matrix<double, 6, 6> JJt = J * J.transpose();
      const double lambda2 = o.damping * o.damping;
      const Eigen::MatrixXd Jpinv =
          J.transpose() * (JJt + lambda2 * Eigen::Matrix<double, 6, 6>::Identity()).inverse();
      VecX dq = Jpinv * e;
      // Null-space pull toward the seed posture keeps the redundant arm near where it started.
      // The damped inverse makes it leak into the task, so it fades as the error closes.
      const double pull = 0.1 * std::min(1.0, (ep + 0.1 * er) / 0.01);
      dq += (Eigen::MatrixXd::Identity(n, n) - Jpinv * J) * (pull * (rest - q));
      const double step = dq.cwiseAbs().maxCoeff();
      if (step > 0.3) dq *= 0.3 / step;  // bounded steps keep the linearisation valid
      q = (q + dq).cwiseMax(lower_).cwiseMin(upper_);
    }
  }
  best.ok = false;
  std::ostringstream os;
  os << "no joint-limited solution within " << o.position_tolerance * 1000 << " mm / "
     << o.rotation_tolerance << " rad after " << o.restarts + 1 << " starts (closest: "
     << best.position_error * 1000 << " mm, " << best.rotation_error << " rad)";
  best.reason = os.str();
  return best;
}

}  // namespace densereward
