#pragma once
/// An independent, minimal URDF reader for the tests (tinyxml directly, not the core loader nor
/// urdfdom): link inertials, joint origins/axes, top-level F/T sensors, and a naive forward
/// kinematics over URDF links. The tests compare the core's results against it.

#include <tinyxml.h>

#include <Eigen/Geometry>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "test_util.hpp"
#include "wbe/core/dynamics.hpp"

namespace wbe::core::test {

using Pose = Eigen::Isometry3d;

struct RefLink {
  std::string name;
  double mass = 0.0;
  Vec3 com = Vec3::Zero();       ///< in the link frame
  Mat3 I_com = Mat3::Zero();     ///< about the COM, link axes
  std::string parent_joint;      ///< "" for the root
  std::vector<std::string> child_joints;
};

struct RefJoint {
  std::string name;
  std::string type;
  std::string parent;
  std::string child;
  Pose origin = Pose::Identity();  ///< child frame in parent frame at q = 0
  Vec3 axis = Vec3::UnitX();       ///< unit, child frame
  bool moving() const { return type == "revolute" || type == "continuous" || type == "prismatic"; }
};

struct RefSensor {
  std::string name;
  std::string joint;
  std::string frame;      ///< child | parent | sensor
  std::string direction;  ///< child_to_parent | parent_to_child
  Pose origin = Pose::Identity();
};

struct RefUrdf {
  std::map<std::string, RefLink> links;
  std::map<std::string, RefJoint> joints;
  std::vector<RefSensor> sensors;
  std::string root;
};

namespace detail {
inline Vec3 ParseVec3(const char* text, const Vec3& fallback) {
  if (text == nullptr) {
    return fallback;
  }
  std::istringstream in(text);
  Vec3 v;
  in >> v.x() >> v.y() >> v.z();
  if (in.fail()) {
    throw std::runtime_error(std::string("bad vector '") + text + "'");
  }
  return v;
}
inline Pose ParseOrigin(const TiXmlElement* parent) {
  Pose X = Pose::Identity();
  const TiXmlElement* origin = parent == nullptr ? nullptr : parent->FirstChildElement("origin");
  if (origin != nullptr) {
    const Vec3 xyz = ParseVec3(origin->Attribute("xyz"), Vec3::Zero());
    const Vec3 rpy = ParseVec3(origin->Attribute("rpy"), Vec3::Zero());
    X.linear() = RpyRotation(rpy.x(), rpy.y(), rpy.z());
    X.translation() = xyz;
  }
  return X;
}
inline double Attr(const TiXmlElement* e, const char* name) {
  double value = 0.0;
  if (e == nullptr || e->QueryDoubleAttribute(name, &value) != TIXML_SUCCESS) {
    return 0.0;
  }
  return value;
}
inline std::string ChildText(const TiXmlElement* e, const char* name) {
  const TiXmlElement* c = e == nullptr ? nullptr : e->FirstChildElement(name);
  return c != nullptr && c->GetText() != nullptr ? c->GetText() : "";
}
}  // namespace detail

inline RefUrdf ReadUrdf(const std::filesystem::path& path) {
  TiXmlDocument doc(path.string());
  if (!doc.LoadFile()) {
    throw std::runtime_error(path.string() + ": " + doc.ErrorDesc());
  }
  const TiXmlElement* robot = doc.RootElement();
  RefUrdf urdf;
  for (const TiXmlElement* e = robot->FirstChildElement("link"); e != nullptr;
       e = e->NextSiblingElement("link")) {
    RefLink link;
    link.name = e->Attribute("name");
    if (const TiXmlElement* inertial = e->FirstChildElement("inertial")) {
      const Pose X = detail::ParseOrigin(inertial);
      link.mass = detail::Attr(inertial->FirstChildElement("mass"), "value");
      link.com = X.translation();
      const TiXmlElement* in = inertial->FirstChildElement("inertia");
      Mat3 I;
      I << detail::Attr(in, "ixx"), detail::Attr(in, "ixy"), detail::Attr(in, "ixz"),
          detail::Attr(in, "ixy"), detail::Attr(in, "iyy"), detail::Attr(in, "iyz"),
          detail::Attr(in, "ixz"), detail::Attr(in, "iyz"), detail::Attr(in, "izz");
      link.I_com = X.linear() * I * X.linear().transpose();
    }
    urdf.links[link.name] = link;
  }
  for (const TiXmlElement* e = robot->FirstChildElement("joint"); e != nullptr;
       e = e->NextSiblingElement("joint")) {
    RefJoint joint;
    joint.name = e->Attribute("name");
    joint.type = e->Attribute("type");
    joint.parent = e->FirstChildElement("parent")->Attribute("link");
    joint.child = e->FirstChildElement("child")->Attribute("link");
    joint.origin = detail::ParseOrigin(e);
    const TiXmlElement* axis = e->FirstChildElement("axis");
    joint.axis = detail::ParseVec3(axis == nullptr ? nullptr : axis->Attribute("xyz"),
                                   Vec3::UnitX())
                     .normalized();
    urdf.links.at(joint.child).parent_joint = joint.name;
    urdf.links.at(joint.parent).child_joints.push_back(joint.name);
    urdf.joints[joint.name] = joint;
  }
  for (const auto& [name, link] : urdf.links) {
    if (link.parent_joint.empty()) {
      urdf.root = name;
    }
  }
  // Top-level <sensor type="force_torque"> only (the <gazebo> copies are nested, not direct).
  for (const TiXmlElement* e = robot->FirstChildElement("sensor"); e != nullptr;
       e = e->NextSiblingElement("sensor")) {
    const char* type = e->Attribute("type");
    if (type == nullptr || std::string(type) != "force_torque") {
      continue;
    }
    RefSensor sensor;
    sensor.name = e->Attribute("name");
    sensor.joint = e->FirstChildElement("parent")->Attribute("joint");
    const TiXmlElement* ft = e->FirstChildElement("force_torque");
    sensor.frame = detail::ChildText(ft, "frame");
    sensor.direction = detail::ChildText(ft, "measure_direction");
    sensor.origin = detail::ParseOrigin(e);
    urdf.sensors.push_back(sensor);
  }
  return urdf;
}

/// Pose of every URDF link in the root link's frame; q by joint name (missing = 0).
inline std::map<std::string, Pose> LinkPosesInRoot(const RefUrdf& urdf,
                                                   const std::map<std::string, double>& q) {
  std::map<std::string, Pose> poses;
  std::vector<std::string> stack{urdf.root};
  poses[urdf.root] = Pose::Identity();
  while (!stack.empty()) {
    const std::string name = stack.back();
    stack.pop_back();
    for (const std::string& jn : urdf.links.at(name).child_joints) {
      const RefJoint& j = urdf.joints.at(jn);
      const auto it = q.find(jn);
      const double qj = it == q.end() ? 0.0 : it->second;
      Pose motion = Pose::Identity();
      if (j.type == "revolute" || j.type == "continuous") {
        motion.linear() = Eigen::AngleAxisd(qj, j.axis).toRotationMatrix();
      } else if (j.type == "prismatic") {
        motion.translation() = qj * j.axis;
      }
      poses[j.child] = poses.at(name) * j.origin * motion;
      stack.push_back(j.child);
    }
  }
  return poses;
}

/// Every link in the URDF subtree rooted at `link` (itself included).
inline std::vector<std::string> Subtree(const RefUrdf& urdf, const std::string& link) {
  std::vector<std::string> out{link};
  for (size_t i = 0; i < out.size(); ++i) {
    for (const std::string& jn : urdf.links.at(out[i]).child_joints) {
      out.push_back(urdf.joints.at(jn).child);
    }
  }
  return out;
}

/// Every frame's pose against a naive URDF forward kinematics (tinyxml, link by link).
inline void ExpectFramePosesMatchUrdf(const Model& model, const std::filesystem::path& urdf,
                                      int trials, double tol) {
  const RefUrdf ref = ReadUrdf(urdf);
  Data data(model);
  for (int trial = 0; trial < trials; ++trial) {
    const VecX q = RandomVector(model.nq(), 2.0);
    std::map<std::string, double> q_by_name;
    for (int i = 0; i < model.nq(); ++i) {
      q_by_name[model.joints()[i].name] = q[i];
    }
    ASSERT_EQ(ForwardKinematics(model, &data, q), Status::kOk);
    const auto poses = LinkPosesInRoot(ref, q_by_name);
    const Pose X_base_root = poses.at(model.base_link()).inverse();
    for (const auto& [name, X_root_link] : poses) {
      const Pose expected = X_base_root * X_root_link;
      const Transform X = FramePose(model, data, model.FrameIndexOf(name));
      EXPECT_TRUE(AllNear(X.R, Mat3(expected.linear()), tol)) << name;
      EXPECT_TRUE(AllNear(X.p, Vec3(expected.translation()), tol)) << name;
    }
  }
}

}  // namespace wbe::core::test
