// What the contacts of one physics step say about an episode: how many fingers touch the target,
// whether it rests on the table, whether the robot touches the scene (beyond the contacts it had
// at rest) or strikes the object. The episode runner and MPC's candidate rollouts read contacts
// through this one class, so that both feed the EpisodeTracker the same StateSample for the same
// state.
#pragma once

#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "densereward/physics_backend.h"
#include "densereward/world.h"

namespace densereward {

struct ContactFacts {
  std::set<std::string> finger_links;  // finger links touching the target
  bool object_on_table = false;
  bool robot_scene = false;            // a robot link on a scene body, not there at rest
  bool arm_object = false;             // the arm or palm on the target, or a finger striking it
  double object_penetration = 0.0;     // the target's deepest penetration into anything the engine reports (m)
  [[nodiscard]] int finger_contacts() const { return static_cast<int>(finger_links.size()); }
  [[nodiscard]] bool colliding() const { return robot_scene || arm_object; }
};

class ContactProbe {
 public:
  // `object`, `table`: indices into world.bodies (table -1 when there is none). A finger pushing
  // the object harder than `impact_force` (N) is a collision.
  ContactProbe(const WorldSpec& world, int object, int table, double impact_force);

  // The robot-scene contacts present at rest (e.g. the base on the table): never a collision.
  void set_baseline(const std::vector<Contact>& contacts) { baseline_ = robot_scene_pairs(contacts); }
  [[nodiscard]] ContactFacts read(const std::vector<Contact>& contacts) const;
  // The robot's finger links (children of finger joints and of joints mimicking them).
  [[nodiscard]] int finger_count() const { return finger_count_; }
  // "link / body" of the first robot-scene contact not present at rest ("arm / object" if none).
  [[nodiscard]] std::string collision_text(const std::vector<Contact>& contacts) const;

 private:
  [[nodiscard]] bool is_robot_link(const std::string& name) const { return links_.count(name) > 0; }
  [[nodiscard]] std::set<std::pair<std::string, std::string>> robot_scene_pairs(const std::vector<Contact>& contacts) const;

  std::set<std::string> links_;
  std::map<std::string, std::string> finger_links_;
  int finger_count_ = 0;  // a finger's link -> the finger (finger_parts)
  std::string object_, table_;
  double impact_force_;
  std::set<std::pair<std::string, std::string>> baseline_;
};

}  // namespace densereward
