#include "robot_tree.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <map>
#include <set>

namespace densereward::multibody {

Principal principal_axes(const Eigen::Matrix3d& inertia) {
  Principal p;
  const Eigen::Matrix3d sym = 0.5 * (inertia + inertia.transpose());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(sym);
  p.moments = eig.eigenvalues();
  p.axes = eig.eigenvectors();
  if (p.axes.determinant() < 0) p.axes.col(2) = -p.axes.col(2);
  // A diagonal inertia keeps its own axes (the solver may permute them otherwise), so bodies
  // with axis-aligned inertias get frames along their link frames.
  if ((sym - Eigen::Matrix3d(sym.diagonal().asDiagonal())).cwiseAbs().maxCoeff() <= 1e-12 * sym.norm()) {
    p.moments = sym.diagonal();
    p.axes.setIdentity();
  }
  return p;
}

Inertial combine(const Inertial& a, const Inertial& b, const Pose& b_in_a) {
  Inertial out;
  out.mass = a.mass + b.mass;
  const Vec3 b_com = b_in_a * b.com;
  if (out.mass <= 0) return out;
  out.com = (a.mass * a.com + b.mass * b_com) / out.mass;
  auto shifted = [](const Eigen::Matrix3d& i_com, double m, const Vec3& d) {
    return Eigen::Matrix3d(i_com + m * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose()));
  };
  const Eigen::Matrix3d rb = b_in_a.linear();
  out.inertia = shifted(a.inertia, a.mass, a.com - out.com) +
                shifted(rb * b.inertia * rb.transpose(), b.mass, b_com - out.com);
  return out;
}

Result<RobotTree> make_robot_tree(const RobotSpec& robot, const std::string& backend) {
  RobotTree t;
  std::map<std::string, int> link_index;
  for (size_t i = 0; i < robot.links.size(); ++i) {
    if (!link_index.emplace(robot.links[i].name, static_cast<int>(i)).second)
      return Status::error(backend + ": duplicate link name '" + robot.links[i].name + "'");
  }
  t.link_index = link_index;
  if (!link_index.count(robot.base_link))
    return Status::error(backend + ": the base link '" + robot.base_link + "' is not a link of the robot");

  auto listed = [](const std::vector<std::string>& v, const std::string& n) {
    return std::find(v.begin(), v.end(), n) != v.end();
  };
  t.joint_role.assign(robot.joints.size(), JointRole::kPassive);
  for (size_t j = 0; j < robot.joints.size(); ++j) {
    const JointSpec& js = robot.joints[j];
    if (js.type == JointSpec::Type::kFloating || js.type == JointSpec::Type::kPlanar)
      return Status::error(backend + ": joint '" + js.name + "' of robot '" + robot.source + "' is " +
                           (js.type == JointSpec::Type::kFloating ? "floating" : "planar") + "; the " +
                           backend + " backend builds revolute, continuous, prismatic and fixed joints only");
    if (!link_index.count(js.parent) || !link_index.count(js.child))
      return Status::error(backend + ": joint '" + js.name + "' connects unknown links '" + js.parent +
                           "' and '" + js.child + "'");
    if (listed(robot.arm_joints, js.name)) {
      t.joint_role[j] = JointRole::kArm;
    } else if (listed(robot.finger_joints, js.name)) {
      t.joint_role[j] = JointRole::kFinger;
    } else if (!js.mimic_joint.empty() && listed(robot.finger_joints, js.mimic_joint)) {
      t.joint_role[j] = JointRole::kMimicFinger;
    } else if (!js.mimic_joint.empty()) {
      return Status::error(backend + ": joint '" + js.name + "' mimics '" + js.mimic_joint +
                           "', which is not a finger joint; the " + backend +
                           " backend couples finger joints only");
    }
    if (t.joint_role[j] != JointRole::kPassive && js.type == JointSpec::Type::kFixed)
      return Status::error(backend + ": joint '" + js.name + "' is controlled but fixed");
    if (t.joint_role[j] == JointRole::kFinger || t.joint_role[j] == JointRole::kMimicFinger) {
      t.finger_joints.push_back(static_cast<int>(j));
      if (js.upper > 0) t.finger_travel = js.upper;
    }
  }
  for (const std::string& name : robot.arm_joints) {
    auto it = std::find_if(robot.joints.begin(), robot.joints.end(),
                           [&](const JointSpec& j) { return j.name == name; });
    if (it == robot.joints.end())
      return Status::error(backend + ": arm joint '" + name + "' is not a joint of the robot");
    t.arm_joints.push_back(static_cast<int>(it - robot.joints.begin()));
  }

  // Groups in tree order: joints come parent before child, so a parent's group exists first.
  t.link_group.assign(robot.links.size(), -1);
  t.link_in_group.assign(robot.links.size(), Pose::Identity());
  const int base = link_index.at(robot.base_link);
  Group root;
  root.root_link = robot.base_link;
  t.groups.push_back(root);
  t.link_group[static_cast<size_t>(base)] = 0;
  for (size_t j = 0; j < robot.joints.size(); ++j) {
    const JointSpec& js = robot.joints[j];
    const int parent = link_index.at(js.parent), child = link_index.at(js.child);
    const int pg = t.link_group[static_cast<size_t>(parent)];
    if (pg < 0)
      return Status::error(backend + ": joint '" + js.name + "' hangs from link '" + js.parent +
                           "', which is not reached from the base link '" + robot.base_link + "'");
    if (t.link_group[static_cast<size_t>(child)] >= 0)
      return Status::error(backend + ": link '" + js.child + "' has two parent joints (a closed chain)");
    if (js.type == JointSpec::Type::kFixed) {
      t.link_group[static_cast<size_t>(child)] = pg;
      t.link_in_group[static_cast<size_t>(child)] = t.link_in_group[static_cast<size_t>(parent)] * js.origin;
    } else {
      Group g;
      g.root_link = js.child;
      g.parent = pg;
      g.joint = static_cast<int>(j);
      t.groups.push_back(g);
      t.link_group[static_cast<size_t>(child)] = static_cast<int>(t.groups.size()) - 1;
    }
  }
  for (size_t l = 0; l < robot.links.size(); ++l) {
    const int g = t.link_group[l];
    if (g < 0)
      return Status::error(backend + ": link '" + robot.links[l].name + "' is not connected to the base link");
    Group& grp = t.groups[static_cast<size_t>(g)];
    const Pose& in_group = t.link_in_group[l];
    grp.inertial = combine(grp.inertial, robot.links[l].inertial, in_group);
    for (Geometry c : robot.links[l].collisions) {
      c.origin = in_group * c.origin;
      grp.collisions.push_back(c);
    }
  }
  return t;
}

Result<std::map<std::string, int>> index_bodies(const WorldSpec& world, const std::string& backend) {
  std::set<std::string> names;
  for (const LinkSpec& l : world.robot.links) names.insert(l.name);
  std::map<std::string, int> index;
  for (size_t b = 0; b < world.bodies.size(); ++b) {
    if (!names.insert(world.bodies[b].name).second)
      return Status::error(backend + ": body '" + world.bodies[b].name + "' has the name of another body or robot link");
    index[world.bodies[b].name] = static_cast<int>(b);
  }
  return index;
}

}  // namespace densereward::multibody
