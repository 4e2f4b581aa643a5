// Demonstrations recorded by others in robosuite's HDF5 layout (robosuite's
// gather_demonstrations_as_hdf5; LIBERO, MimicGen and RoboCasa files share it): `data` with the
// attributes env and env_info, and per demo_N the datasets states (T x (1 + nq + nv): time, qpos,
// qvel of the recording's MuJoCo model), actions (T x A) and the attribute model_file, that model's
// whole MJCF.
//
// A demonstration is replayed by state, never by actions (replaying actions diverges): its model is
// compiled by Debian's MuJoCo 2.2 after the MuJoCo 3 attributes robosuite writes are turned into
// their 2.2 equivalents and the recording machine's asset paths are found again (mjcf_for_mujoco22),
// and each row of states is set (time, qpos, qvel) and forwarded (DemoReplay).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "densereward/physics_backend.h"
#include "densereward/types.h"

struct mjModel_;
struct mjData_;

namespace densereward {

struct RobosuiteDemo {
  std::string name;       // "demo_3"
  std::string model_xml;  // model_file, as recorded
  Eigen::MatrixXd states;
  Eigen::MatrixXd actions;
};

class RobosuiteDemoFile {
 public:
  // ConfigError naming the file when it is not HDF5 or has no data group of demo_N groups.
  explicit RobosuiteDemoFile(std::string path);
  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] const std::string& env() const { return env_; }            // "Lift", "PickPlaceCan", ...
  // The recording's environment arguments (robosuite's env_info JSON: its controller, what its
  // actions mean); empty when the file has none.
  [[nodiscard]] const std::string& env_info() const { return env_info_; }
  [[nodiscard]] const std::vector<std::string>& demos() const { return demos_; }  // demo_1, demo_2, ... in number order
  // ConfigError naming the file and the demo: no model_file, no states or actions, rows that differ
  // in number, values that are not finite.
  [[nodiscard]] RobosuiteDemo read(const std::string& demo) const;

 private:
  std::string path_, env_, env_info_;
  std::vector<std::string> demos_;
};

// The model's MJCF for MuJoCo 2.2 (see the header comment), and what was changed.
struct Mujoco22Mjcf {
  std::string xml;
  std::vector<std::string> changes;  // "texture 'texplane': colorspace dropped", ...
};
// Every file="..." is looked for as written, then, for a path inside robosuite's models/assets/, at
// the same place under each of `asset_dirs` (an installed robosuite's models/assets, --assets).
// ConfigError naming `what` and the first file found nowhere, or an XML error with its line.
Mujoco22Mjcf mjcf_for_mujoco22(const std::string& xml, const std::vector<std::string>& asset_dirs,
                               const std::string& what);

// What a replay compiles of that MJCF: the model without its textures (<texture> elements and the
// materials' texture="..."). A replay reads poses, contacts and the materials' colours, and the
// product's renderer draws robosuite's scene in those colours; decoding robosuite's PNG textures
// was about a third of compiling a demo. ConfigError naming `what` for XML that does not parse.
std::string mjcf_without_textures(const std::string& xml, const std::string& what);

// One demonstration's compiled model with a state set in it.
class DemoReplay {
 public:
  // Compiles `xml` (MuJoCo 2.2 MJCF with absolute asset paths); ConfigError naming `what` with
  // MuJoCo's message. model() may change after set_state (a state that needs more room than the
  // first compile gave); a model it returned before stays valid as long as the replay.
  DemoReplay(const std::string& xml, std::string what);
  ~DemoReplay();
  DemoReplay(const DemoReplay&) = delete;
  DemoReplay& operator=(const DemoReplay&) = delete;

  [[nodiscard]] int state_width() const;  // 1 + nq + nv
  // Sets time, qpos and qvel from one row of states and forwards (positions, contacts).
  // ConfigError naming the demo when the row's width is not state_width().
  void set_state(const Eigen::VectorXd& row);
  // World poses after set_state; ConfigError naming the body, site or joint when the model has none.
  [[nodiscard]] Pose body_pose(const std::string& body) const;
  [[nodiscard]] Pose site_pose(const std::string& site) const;
  [[nodiscard]] double joint_position(const std::string& joint) const;
  // The contacts of the state, between the bodies' names (the robot model's links are named as
  // its bodies), with their normal forces.
  [[nodiscard]] std::vector<Contact> contacts() const;
  // Whether any geom of body `a` (or of bodies below it, with `subtree`) touches any geom of `b`.
  [[nodiscard]] bool touching(const std::string& a, const std::string& b, bool subtree = false) const;

  [[nodiscard]] const mjModel_* model() const { return m_; }
  [[nodiscard]] const std::string& what() const { return what_; }

 private:
  [[nodiscard]] int id(int type, const std::string& name, const char* kind) const;
  // The room a replay's model is compiled with (the constructor says why); the text as written
  // while the model has less room than it asks for; models replaced by a larger one.
  static constexpr int kReplayConstraintRows = 1000, kReplayContacts = 500;
  std::string what_;
  mjModel_* m_ = nullptr;
  mjData_* d_ = nullptr;
  std::string as_written_;
  std::vector<mjModel_*> retired_;
};

}  // namespace densereward
