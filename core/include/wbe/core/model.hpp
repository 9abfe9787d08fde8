#pragma once
/// The robot model: built once from a URDF (setup), then immutable and shared read-only.
///
/// Structure (see docs/model.md):
///  * Links joined by fixed joints are merged into composite rigid *bodies*. Body 0 holds the
///    base link. Every other body is entered through one inbound joint: a moving joint
///    (revolute, continuous, prismatic: one degree of freedom) or the fixed joint of a
///    *selected* F/T sensor, which stays a cut so the wrench across it can be computed.
///  * A body's frame is the moving frame of its inbound joint, with the joint axis along +z.
///    Every URDF link (massless ones too) is a named Frame with a fixed pose in one body.
///  * Joints (the moving ones) are indexed 0..nq-1 in alphabetical order of their names, so the
///    order is stable whatever the URDF's element order or the chosen base link.
///  * Bodies are in topological order (parent index < child index).
///  * Cutting at the selected F/T sensor joints splits the bodies into SubModels.

#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "wbe/core/spatial.hpp"

namespace wbe::core {

using BodyIndex = int;
using JointIndex = int;
using FrameIndex = int;
using SensorIndex = int;
using SubModelIndex = int;
inline constexpr int kNone = -1;

enum class JointType { kRevolute, kContinuous, kPrismatic };
std::string_view ToString(JointType type);

/// A moving joint (one degree of freedom).
struct Joint {
  std::string name;
  JointType type = JointType::kRevolute;
  std::string parent_link;  ///< as in the URDF
  std::string child_link;   ///< as in the URDF
  Vec3 axis_urdf = Vec3::UnitZ();  ///< unit axis in the URDF joint (= child link) frame
  bool has_position_limits = false;
  double lower = 0.0;         ///< [rad] or [m]
  double upper = 0.0;         ///< [rad] or [m]
  double velocity_limit = 0.0;  ///< [rad/s] or [m/s]; 0 when the URDF gives none
  double effort_limit = 0.0;    ///< [N m] or [N]; 0 when the URDF gives none
  BodyIndex body = kNone;       ///< the body this joint moves (its tree child)
  /// True when the chosen base makes the URDF child the tree parent. q keeps the URDF's sign.
  bool reversed = false;
};

enum class BodyJointKind { kBase, kMoving, kSensorCut };

/// A composite rigid body.
struct Body {
  std::string name;  ///< name of the link that roots the composite
  BodyIndex parent = kNone;
  BodyJointKind kind = BodyJointKind::kBase;
  JointIndex joint = kNone;    ///< for kMoving
  SensorIndex sensor = kNone;  ///< for kSensorCut
  /// Pose of the inbound joint frame in the parent body at q = 0 (motion is about/along its +z).
  Transform X_parent_joint;
  /// Inertia of every link merged into this body, about the body origin, in body coordinates.
  SpatialInertia inertia;
  SubModelIndex submodel = kNone;
  std::vector<BodyIndex> children;
  std::vector<std::string> links;  ///< URDF links merged into this body
};

/// A named frame (every URDF link is one) rigidly attached to a body.
struct Frame {
  std::string name;
  BodyIndex body = kNone;
  Transform X_body_frame;  ///< pose of the frame in its body
};

enum class FtFrameKind { kChild, kParent, kSensor };
enum class FtDirection { kChildToParent, kParentToChild };
std::string_view ToString(FtFrameKind kind);
std::string_view ToString(FtDirection direction);

/// A six-axis F/T sensor from a top-level <sensor type="force_torque"> element.
struct FtSensor {
  std::string name;
  std::string joint_name;   ///< the fixed joint that carries it
  std::string parent_link;  ///< URDF parent of that joint
  std::string child_link;   ///< URDF child of that joint
  FtFrameKind frame_kind = FtFrameKind::kChild;
  FtDirection direction = FtDirection::kChildToParent;
  Transform X_child_sensor;  ///< the <origin>; used only for frame_kind == kSensor
  /// The measurement frame: child_link, parent_link, or "<sensor name>_ft_frame" for kSensor.
  FrameIndex frame = kNone;
  BodyIndex body = kNone;  ///< tree-child body of the cut (its inbound joint is the sensor joint)
  /// True when the URDF child link lies in `body` (false when the base is on the child side).
  bool child_is_tree_child = true;
  SubModelIndex parent_side = kNone;  ///< sub-model holding the URDF parent link
  SubModelIndex child_side = kNone;   ///< sub-model holding the URDF child link
};

/// One piece of the tree cut at the selected F/T sensors.
struct SubModel {
  std::string name;  ///< the link at the piece's root (nearest the base)
  std::vector<BodyIndex> bodies;
  std::vector<FrameIndex> frames;  ///< every frame in the piece: candidate contact frames
  struct Boundary {
    SensorIndex sensor = kNone;
    bool on_child_side = false;  ///< the sub-model holds the sensor's URDF child link
  };
  std::vector<Boundary> sensors;
};

struct ModelOptions {
  /// F/T sensors to keep as cuts; std::nullopt selects every sensor in the URDF.
  /// The joints of the others are merged like any fixed joint.
  std::optional<std::vector<std::string>> sensors;
  /// The floating base link; empty means the URDF root.
  std::string base_link;
};

class Model {
 public:
  /// Setup: parses and validates a URDF file. Throws wbe::core::ModelError naming the file and
  /// the element on any defect (see docs/model.md for the list).
  static Model FromUrdfFile(const std::filesystem::path& urdf, const ModelOptions& options = {});
  /// Setup: as FromUrdfFile, from XML text; `source_name` is used in error messages.
  static Model FromUrdfString(const std::string& xml, const ModelOptions& options = {},
                              const std::string& source_name = "<string>");

  [[nodiscard]] int nq() const { return static_cast<int>(joints_.size()); }
  [[nodiscard]] int nbodies() const { return static_cast<int>(bodies_.size()); }
  [[nodiscard]] const std::string& robot_name() const { return robot_name_; }
  [[nodiscard]] const std::string& source() const { return source_; }
  [[nodiscard]] const std::string& base_link() const { return frames_[0].name; }
  [[nodiscard]] const std::vector<Joint>& joints() const { return joints_; }
  [[nodiscard]] const std::vector<Body>& bodies() const { return bodies_; }
  [[nodiscard]] const std::vector<Frame>& frames() const { return frames_; }
  [[nodiscard]] const std::vector<FtSensor>& sensors() const { return sensors_; }
  [[nodiscard]] const std::vector<SubModel>& submodels() const { return submodels_; }
  /// Every F/T sensor the URDF declares, selected or not.
  [[nodiscard]] const std::vector<std::string>& all_sensor_names() const {
    return all_sensor_names_;
  }
  [[nodiscard]] double total_mass() const { return total_mass_; }
  /// Defects that do not stop the model from loading (e.g. an inertia that breaks the triangle
  /// inequality, as some official iCub models have), each "source:line: element: what".
  [[nodiscard]] const std::vector<std::string>& warnings() const { return warnings_; }

  /// Lookups; std::nullopt when absent.
  [[nodiscard]] std::optional<JointIndex> FindJoint(std::string_view name) const;
  [[nodiscard]] std::optional<FrameIndex> FindFrame(std::string_view name) const;
  [[nodiscard]] std::optional<SensorIndex> FindSensor(std::string_view name) const;
  /// Setup lookups that throw ModelError with the known names when absent.
  [[nodiscard]] JointIndex JointIndexOf(std::string_view name) const;
  [[nodiscard]] FrameIndex FrameIndexOf(std::string_view name) const;
  [[nodiscard]] SensorIndex SensorIndexOf(std::string_view name) const;
  /// The sub-model a frame lies in.
  [[nodiscard]] SubModelIndex SubModelOfFrame(FrameIndex frame) const {
    return bodies_[frames_[frame].body].submodel;
  }

 private:
  friend class ModelBuilder;
  Model() = default;
  std::string robot_name_;
  std::string source_;
  std::vector<Joint> joints_;
  std::vector<Body> bodies_;
  std::vector<Frame> frames_;  ///< frames_[0] is the base link; sensor frames follow links
  std::vector<FtSensor> sensors_;
  std::vector<SubModel> submodels_;
  std::vector<std::string> all_sensor_names_;
  double total_mass_ = 0.0;
  std::vector<std::string> warnings_;
  std::map<std::string, int, std::less<>> joint_by_name_, frame_by_name_, sensor_by_name_;
};

/// Thrown by setup functions; what() names the source and the offending element.
class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace wbe::core
