#include "core/episode/contact_probe.h"

#include <algorithm>

#include "core/kinematics/robot_kinematics.h"

namespace densereward {

ContactProbe::ContactProbe(const WorldSpec& world, int object, int table, double impact_force)
    : object_(world.bodies[static_cast<size_t>(object)].name),
      table_(table >= 0 ? world.bodies[static_cast<size_t>(table)].name : std::string()),
      impact_force_(impact_force) {
  for (const LinkSpec& l : world.robot.links) links_.insert(l.name);
  finger_links_ = finger_parts(world.robot);
  std::set<std::string> fingers;
  for (const auto& [link, finger] : finger_links_) fingers.insert(finger);
  finger_count_ = static_cast<int>(fingers.size());
}

ContactFacts ContactProbe::read(const std::vector<Contact>& contacts) const {
  ContactFacts f;
  for (const Contact& c : contacts) {
    const bool a_obj = c.body_a == object_, b_obj = c.body_b == object_;
    if (!a_obj && !b_obj) continue;
    const std::string& other = a_obj ? c.body_b : c.body_a;
    f.object_penetration = std::max(f.object_penetration, -c.distance);
    if (other == table_ && !table_.empty()) f.object_on_table = true;
    if (!is_robot_link(other)) continue;
    if (auto finger = finger_links_.find(other); finger != finger_links_.end()) {
      f.finger_links.insert(finger->second);
      // A finger striking the object (pushing far harder than it can squeeze) is a collision.
      if (c.normal_force > impact_force_) f.arm_object = true;
    } else {
      f.arm_object = true;  // the arm or the palm on the object
    }
  }
  for (const auto& pair : robot_scene_pairs(contacts))
    if (!baseline_.count(pair)) f.robot_scene = true;
  return f;
}

std::string ContactProbe::collision_text(const std::vector<Contact>& contacts) const {
  for (const auto& pair : robot_scene_pairs(contacts))
    if (!baseline_.count(pair)) return pair.first + " / " + pair.second;
  return "arm / object";
}

std::set<std::pair<std::string, std::string>> ContactProbe::robot_scene_pairs(const std::vector<Contact>& contacts) const {
  std::set<std::pair<std::string, std::string>> out;
  for (const Contact& c : contacts) {
    const bool ra = is_robot_link(c.body_a), rb = is_robot_link(c.body_b);
    if (ra == rb) continue;
    const std::string& link = ra ? c.body_a : c.body_b;
    const std::string& body = ra ? c.body_b : c.body_a;
    if (body == object_) continue;
    out.insert({link, body});
  }
  return out;
}

}  // namespace densereward
