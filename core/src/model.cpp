#include "wbe/core/model.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <Eigen/Eigenvalues>
#include <urdf_model/model.h>

#include "urdf_loader.hpp"

namespace wbe::core {

std::string_view ToString(JointType type) {
  switch (type) {
    case JointType::kRevolute:
      return "revolute";
    case JointType::kContinuous:
      return "continuous";
    case JointType::kPrismatic:
      return "prismatic";
  }
  return "?";
}

std::string_view ToString(FtFrameKind kind) {
  switch (kind) {
    case FtFrameKind::kChild:
      return "child";
    case FtFrameKind::kParent:
      return "parent";
    case FtFrameKind::kSensor:
      return "sensor";
  }
  return "?";
}

std::string_view ToString(FtDirection direction) {
  return direction == FtDirection::kChildToParent ? "child_to_parent" : "parent_to_child";
}

namespace {

Transform ToTransform(const urdf::Pose& pose) {
  const Eigen::Quaterniond q(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z);
  return {q.normalized().toRotationMatrix(),
          Vec3(pose.position.x, pose.position.y, pose.position.z)};
}

/// A rotation R with R * e_z == a (a unit). Exact identity / half-turn for (anti)aligned axes.
Mat3 RotationZTo(const Vec3& a) {
  if (a.z() > 1.0 - 1e-12) {
    return Mat3::Identity();
  }
  if (a.z() < -1.0 + 1e-12) {
    return Eigen::AngleAxisd(M_PI, Vec3::UnitX()).toRotationMatrix();
  }
  return Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), a).toRotationMatrix();
}

std::string JoinNames(const std::vector<std::string>& names, size_t max_count = 12) {
  std::string out;
  for (size_t i = 0; i < names.size() && i < max_count; ++i) {
    out += (i == 0 ? "" : ", ") + names[i];
  }
  if (names.size() > max_count) {
    out += ", ... (" + std::to_string(names.size()) + " in all)";
  }
  return out;
}

template <class Map>
std::vector<std::string> Keys(const Map& map) {
  std::vector<std::string> out;
  for (const auto& [k, v] : map) {
    out.push_back(k);
  }
  return out;
}

}  // namespace

/// Builds a Model from a URDF (setup only).
class ModelBuilder {
 public:
  static Model Build(const std::string& xml, const ModelOptions& options,
                     const std::string& source);

 private:
  struct Edge {
    const urdf::Joint* joint;
    std::string neighbour;
    bool forward;  // true: we walk from the URDF parent to the URDF child
  };
  struct PendingJoint {
    std::string name;
    BodyIndex body;
  };
};

Model ModelBuilder::Build(const std::string& xml, const ModelOptions& options,
                          const std::string& source) {
  using detail::Where;
  const detail::UrdfXmlIndex index = detail::IndexUrdfXml(xml, source);
  const std::shared_ptr<urdf::ModelInterface> robot = detail::ParseUrdfdom(xml, source);
  auto link_line = [&](const std::string& n) {
    auto it = index.link_line.find(n);
    return it == index.link_line.end() ? 0 : it->second;
  };
  auto joint_line = [&](const std::string& n) {
    auto it = index.joint_line.find(n);
    return it == index.joint_line.end() ? 0 : it->second;
  };

  Model model;
  model.robot_name_ = robot->getName();
  model.source_ = source;

  // --- joints: supported types, axes ---
  for (const auto& [name, joint] : robot->joints_) {
    const std::string who = "joint '" + name + "': ";
    switch (joint->type) {
      case urdf::Joint::REVOLUTE:
      case urdf::Joint::CONTINUOUS:
      case urdf::Joint::PRISMATIC: {
        const Vec3 axis(joint->axis.x, joint->axis.y, joint->axis.z);
        if (!axis.allFinite() || axis.norm() < 1e-9) {
          throw ModelError(Where(source, joint_line(name)) + who + "<axis> is zero or not finite");
        }
        break;
      }
      case urdf::Joint::FIXED:
        break;
      default:
        throw ModelError(Where(source, joint_line(name)) + who +
                         "unsupported joint type (wbe supports revolute, continuous, prismatic "
                         "and fixed)");
    }
  }

  // --- link inertias ---
  for (const auto& [name, link] : robot->links_) {
    if (!link->inertial) {
      continue;
    }
    const std::string who = "link '" + name + "': ";
    const urdf::Inertial& in = *link->inertial;
    Mat3 I;
    I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
    if (!std::isfinite(in.mass) || !I.allFinite()) {
      throw ModelError(Where(source, link_line(name)) + who + "<inertial> is not finite");
    }
    if (in.mass < 0.0) {
      throw ModelError(Where(source, link_line(name)) + who + "<mass> is negative (" +
                       std::to_string(in.mass) + " kg)");
    }
    const Vec3 ev = Eigen::SelfAdjointEigenSolver<Mat3>(I, Eigen::EigenvaluesOnly).eigenvalues();
    // A point mass (zero rotational inertia) is a legal limit; a negative principal moment is
    // not. The tolerance absorbs the eigensolver's round-off on (near-)zero matrices.
    const double tolerance = 1e-9 * ev.cwiseAbs().maxCoeff() + 1e-15;  // [kg m^2]
    const bool positive = ev.minCoeff() >= -tolerance;
    if (!positive) {
      std::ostringstream msg;
      msg << Where(source, link_line(name)) << who
          << "<inertia> is not positive definite (a principal moment is negative): principal "
             "moments "
          << ev[0] << ", " << ev[1] << ", " << ev[2] << " kg m^2";
      throw ModelError(msg.str());
    }
    // Some official iCub models break the triangle inequality (no real body does); they must
    // still load, so this is a warning that model-info prints, not an error.
    if (ev[0] + ev[1] < ev[2] - tolerance) {  // ascending eigenvalues
      std::ostringstream msg;
      msg << Where(source, link_line(name)) << who
          << "<inertia> is not physical: its principal moments " << ev[0] << ", " << ev[1] << ", "
          << ev[2] << " kg m^2 break the triangle inequality";
      model.warnings_.push_back(msg.str());
    }
  }

  // --- F/T sensors ---
  std::set<std::string, std::less<>> all_sensors;
  for (const auto& s : index.ft_sensors) {
    const auto& joint = robot->joints_.at(s.joint);
    if (joint->type != urdf::Joint::FIXED) {
      throw ModelError(Where(source, s.line) + "sensor '" + s.name + "': parent joint '" +
                       s.joint + "' (line " + std::to_string(joint_line(s.joint)) +
                       ") is not fixed; an F/T sensor must sit on a fixed joint");
    }
    all_sensors.insert(s.name);
  }
  model.all_sensor_names_.assign(all_sensors.begin(), all_sensors.end());
  std::set<std::string, std::less<>> selected;
  if (options.sensors) {
    for (const auto& name : *options.sensors) {
      if (!all_sensors.contains(name)) {
        throw ModelError(Where(source, 0) + "selected F/T sensor '" + name +
                         "' is not in the URDF; its F/T sensors are: " +
                         (model.all_sensor_names_.empty() ? std::string("(none)")
                                                          : JoinNames(model.all_sensor_names_)));
      }
      if (!selected.insert(name).second) {
        throw ModelError(Where(source, 0) + "F/T sensor '" + name + "' is selected twice");
      }
    }
  } else {
    selected = all_sensors;
  }
  std::map<std::string, const detail::FtSensorXml*, std::less<>> cut_joints;  // joint -> sensor
  for (const auto& s : index.ft_sensors) {
    if (selected.contains(s.name)) {
      if (auto [it, fresh] = cut_joints.emplace(s.joint, &s); !fresh) {
        throw ModelError(Where(source, s.line) + "sensors '" + it->second->name + "' and '" +
                         s.name + "' sit on the same joint '" + s.joint + "'");
      }
    }
  }

  // --- base link ---
  std::string base = options.base_link.empty() ? robot->getRoot()->name : options.base_link;
  if (!robot->links_.contains(base)) {
    throw ModelError(Where(source, 0) + "base link '" + base + "' is not a link of the URDF");
  }

  // --- traversal from the base ---
  std::map<std::string, std::vector<Edge>, std::less<>> adjacency;
  for (const auto& [name, joint] : robot->joints_) {
    adjacency[joint->parent_link_name].push_back({joint.get(), joint->child_link_name, true});
    adjacency[joint->child_link_name].push_back({joint.get(), joint->parent_link_name, false});
  }
  for (auto& [name, edges] : adjacency) {
    std::sort(edges.begin(), edges.end(),
              [](const Edge& a, const Edge& b) { return a.joint->name < b.joint->name; });
  }

  struct Visit {
    std::string link;
    BodyIndex body;
    Transform X_body_link;
    const urdf::Joint* from;
  };
  std::vector<PendingJoint> pending;
  std::map<std::string, std::pair<BodyIndex, bool>, std::less<>> cut_body;  // joint -> body, fwd
  model.bodies_.push_back(Body{});
  model.bodies_[0].name = base;
  model.bodies_[0].kind = BodyJointKind::kBase;
  std::vector<Visit> stack{{base, 0, Transform::Identity(), nullptr}};
  while (!stack.empty()) {
    Visit v = std::move(stack.back());
    stack.pop_back();
    Body& body = model.bodies_[v.body];
    body.links.push_back(v.link);
    model.frames_.push_back(Frame{v.link, v.body, v.X_body_link});
    const auto& link = robot->links_.at(v.link);
    if (link->inertial) {
      const urdf::Inertial& in = *link->inertial;
      const Transform X_link_com = ToTransform(in.origin);
      Mat3 I;
      I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
      const Transform X_body_com = v.X_body_link * X_link_com;
      body.inertia += SpatialInertia::FromComInertia(in.mass, X_body_com.p,
                                                     X_body_com.R * I * X_body_com.R.transpose());
      model.total_mass_ += in.mass;
    }
    const auto adj = adjacency.find(v.link);
    if (adj == adjacency.end()) {
      continue;
    }
    // Push in reverse so that children are visited in joint-name order.
    for (auto it = adj->second.rbegin(); it != adj->second.rend(); ++it) {
      const Edge& e = *it;
      if (e.joint == v.from) {
        continue;
      }
      const urdf::Joint& j = *e.joint;
      const Transform O = ToTransform(j.parent_to_joint_origin_transform);
      if (j.type == urdf::Joint::FIXED && !cut_joints.contains(j.name)) {
        stack.push_back({e.neighbour, v.body, v.X_body_link * (e.forward ? O : O.Inverse()), &j});
        continue;
      }
      Body child;
      child.name = e.neighbour;
      child.parent = v.body;
      Transform X_body_neighbour;
      if (j.type == urdf::Joint::FIXED) {
        child.kind = BodyJointKind::kSensorCut;
        child.X_parent_joint = v.X_body_link * (e.forward ? O : O.Inverse());
      } else {
        child.kind = BodyJointKind::kMoving;
        Vec3 axis = Vec3(j.axis.x, j.axis.y, j.axis.z).normalized();
        // Forward:  X_link_neighbour(q) = O * M(axis, q).
        // Reversed: X_link_neighbour(q) = M(axis, q)^-1 * O^-1 = M(-axis, q) * O^-1.
        const Mat3 Ra = RotationZTo(e.forward ? axis : Vec3(-axis));
        if (e.forward) {
          child.X_parent_joint = v.X_body_link * O * Transform{Ra, Vec3::Zero()};
          X_body_neighbour = Transform{Ra.transpose(), Vec3::Zero()};
        } else {
          child.X_parent_joint = v.X_body_link * Transform{Ra, Vec3::Zero()};
          X_body_neighbour = Transform{Ra.transpose(), Vec3::Zero()} * O.Inverse();
        }
      }
      const BodyIndex index_new = model.nbodies();
      model.bodies_[v.body].children.push_back(index_new);
      if (child.kind == BodyJointKind::kMoving) {
        pending.push_back({j.name, index_new});
      } else {
        cut_body[j.name] = {index_new, e.forward};
      }
      model.bodies_.push_back(std::move(child));
      stack.push_back({e.neighbour, index_new, X_body_neighbour, &j});
    }
  }

  // --- moving joints, in name order ---
  std::sort(pending.begin(), pending.end(),
            [](const PendingJoint& a, const PendingJoint& b) { return a.name < b.name; });
  for (const auto& p : pending) {
    const urdf::Joint& j = *robot->joints_.at(p.name);
    Joint out;
    out.name = j.name;
    out.type = j.type == urdf::Joint::PRISMATIC    ? JointType::kPrismatic
               : j.type == urdf::Joint::CONTINUOUS ? JointType::kContinuous
                                                   : JointType::kRevolute;
    out.parent_link = j.parent_link_name;
    out.child_link = j.child_link_name;
    out.axis_urdf = Vec3(j.axis.x, j.axis.y, j.axis.z).normalized();
    if (j.limits) {
      out.has_position_limits = out.type != JointType::kContinuous;
      out.lower = j.limits->lower;
      out.upper = j.limits->upper;
      out.velocity_limit = j.limits->velocity;
      out.effort_limit = j.limits->effort;
    }
    out.body = p.body;
    out.reversed = model.bodies_[p.body].name != j.child_link_name;
    const JointIndex ji = model.nq();
    model.bodies_[p.body].joint = ji;
    model.joint_by_name_[out.name] = ji;
    model.joints_.push_back(std::move(out));
  }
  // A joint must move some inertia: the bodies beyond it, taken together at q = 0, need a
  // positive moment about (or mass along) its axis. Massless links between two joints are
  // legal (iCubNancy01's torso_1 is one); a joint that moves nothing makes M(q) singular.
  {
    std::vector<SpatialInertia> composite(model.bodies_.size());
    for (BodyIndex b = model.nbodies() - 1; b >= 0; --b) {
      composite[b] += model.bodies_[b].inertia;
      const Body& body = model.bodies_[b];
      if (body.kind == BodyJointKind::kMoving) {
        const bool prismatic = model.joints_[body.joint].type == JointType::kPrismatic;
        const double moved = prismatic ? composite[b].mass : composite[b].I(2, 2);
        if (!(moved > 1e-12)) {
          const Joint& j = model.joints_[body.joint];
          throw ModelError(Where(source, joint_line(j.name)) + "joint '" + j.name +
                           "' moves link '" + body.name + "' (line " +
                           std::to_string(link_line(body.name)) +
                           "), but neither it nor any link beyond it has inertia about the "
                           "joint's axis (no <inertial>, or zero mass): a moving body needs "
                           "inertia");
        }
      }
      if (b > 0) {
        composite[body.parent] += composite[b].ToParent(body.X_parent_joint);
      }
    }
  }

  // --- frames by name ---
  for (FrameIndex f = 0; f < static_cast<FrameIndex>(model.frames_.size()); ++f) {
    model.frame_by_name_[model.frames_[f].name] = f;
  }

  // --- sub-models ---
  for (BodyIndex b = 0; b < model.nbodies(); ++b) {
    Body& body = model.bodies_[b];
    if (b == 0 || body.kind == BodyJointKind::kSensorCut) {
      body.submodel = static_cast<SubModelIndex>(model.submodels_.size());
      model.submodels_.push_back(SubModel{body.name, {}, {}, {}});
    } else {
      body.submodel = model.bodies_[body.parent].submodel;
    }
    model.submodels_[body.submodel].bodies.push_back(b);
  }

  // --- sensors, in name order ---
  for (const std::string& name : selected) {
    const auto it = std::find_if(index.ft_sensors.begin(), index.ft_sensors.end(),
                                 [&](const auto& s) { return s.name == name; });
    const detail::FtSensorXml& sx = *it;
    const urdf::Joint& j = *robot->joints_.at(sx.joint);
    FtSensor s;
    s.name = sx.name;
    s.joint_name = sx.joint;
    s.parent_link = j.parent_link_name;
    s.child_link = j.child_link_name;
    s.frame_kind = sx.frame;
    s.direction = sx.direction;
    s.X_child_sensor = sx.origin;
    const auto [body, forward] = cut_body.at(sx.joint);
    s.body = body;
    s.child_is_tree_child = forward;
    const SubModelIndex near = model.bodies_[body].submodel;
    const SubModelIndex far = model.bodies_[model.bodies_[body].parent].submodel;
    s.child_side = forward ? near : far;
    s.parent_side = forward ? far : near;
    switch (s.frame_kind) {
      case FtFrameKind::kChild:
        s.frame = model.frame_by_name_.at(s.child_link);
        break;
      case FtFrameKind::kParent:
        s.frame = model.frame_by_name_.at(s.parent_link);
        break;
      case FtFrameKind::kSensor: {
        const std::string frame_name = s.name + "_ft_frame";
        if (model.frame_by_name_.contains(frame_name)) {
          throw ModelError(Where(source, sx.line) + "sensor '" + s.name + "': its frame name '" +
                           frame_name + "' is already a link's name");
        }
        const Frame& child = model.frames_[model.frame_by_name_.at(s.child_link)];
        s.frame = static_cast<FrameIndex>(model.frames_.size());
        model.frames_.push_back(Frame{frame_name, child.body, child.X_body_frame * sx.origin});
        model.frame_by_name_[frame_name] = s.frame;
        break;
      }
    }
    const SensorIndex si = static_cast<SensorIndex>(model.sensors_.size());
    model.bodies_[body].sensor = si;
    model.submodels_[s.child_side].sensors.push_back({si, true});
    model.submodels_[s.parent_side].sensors.push_back({si, false});
    model.sensor_by_name_[s.name] = si;
    model.sensors_.push_back(std::move(s));
  }
  for (FrameIndex f = 0; f < static_cast<FrameIndex>(model.frames_.size()); ++f) {
    model.submodels_[model.bodies_[model.frames_[f].body].submodel].frames.push_back(f);
  }
  return model;
}

Model Model::FromUrdfString(const std::string& xml, const ModelOptions& options,
                            const std::string& source_name) {
  return ModelBuilder::Build(xml, options, source_name);
}

Model Model::FromUrdfFile(const std::filesystem::path& urdf, const ModelOptions& options) {
  std::ifstream in(urdf, std::ios::binary);
  if (!in) {
    throw ModelError(urdf.string() + ": cannot open the URDF file");
  }
  std::ostringstream text;
  text << in.rdbuf();
  return ModelBuilder::Build(text.str(), options, urdf.string());
}

std::optional<JointIndex> Model::FindJoint(std::string_view name) const {
  auto it = joint_by_name_.find(name);
  return it == joint_by_name_.end() ? std::nullopt : std::optional<JointIndex>(it->second);
}
std::optional<FrameIndex> Model::FindFrame(std::string_view name) const {
  auto it = frame_by_name_.find(name);
  return it == frame_by_name_.end() ? std::nullopt : std::optional<FrameIndex>(it->second);
}
std::optional<SensorIndex> Model::FindSensor(std::string_view name) const {
  auto it = sensor_by_name_.find(name);
  return it == sensor_by_name_.end() ? std::nullopt : std::optional<SensorIndex>(it->second);
}

JointIndex Model::JointIndexOf(std::string_view name) const {
  if (auto j = FindJoint(name)) {
    return *j;
  }
  throw ModelError(source_ + ": no moving joint named '" + std::string(name) +
                   "'; the moving joints are: " + JoinNames(Keys(joint_by_name_)));
}
FrameIndex Model::FrameIndexOf(std::string_view name) const {
  if (auto f = FindFrame(name)) {
    return *f;
  }
  throw ModelError(source_ + ": no frame (link) named '" + std::string(name) + "'");
}
SensorIndex Model::SensorIndexOf(std::string_view name) const {
  if (auto s = FindSensor(name)) {
    return *s;
  }
  throw ModelError(source_ + ": no selected F/T sensor named '" + std::string(name) +
                   "'; the selected sensors are: " + JoinNames(Keys(sensor_by_name_)));
}

}  // namespace wbe::core
