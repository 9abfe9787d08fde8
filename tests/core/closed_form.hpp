#pragma once
/// Tools for the closed-form tests: URDF text built from numbers (so each test keeps its numbers
/// in one place), and a single-body Newton-Euler written independently of the core.

#include <iomanip>
#include <sstream>
#include <string>

#include "test_util.hpp"

namespace wbe::core::test {

inline std::string Num(double v) {
  std::ostringstream s;
  s << std::setprecision(17) << v;
  return s.str();
}
inline std::string Xyz(const Vec3& v) { return Num(v.x()) + " " + Num(v.y()) + " " + Num(v.z()); }

/// <link> with an <inertial> (I_com about the COM in the inertial frame, which has rpy).
inline std::string LinkXml(const std::string& name, double mass, const Vec3& com,
                           const Mat3& I_com, const Vec3& rpy = Vec3::Zero()) {
  std::ostringstream s;
  s << "  <link name=\"" << name << "\">\n"
    << "    <inertial>\n"
    << "      <origin xyz=\"" << Xyz(com) << "\" rpy=\"" << Xyz(rpy) << "\"/>\n"
    << "      <mass value=\"" << Num(mass) << "\"/>\n"
    << "      <inertia ixx=\"" << Num(I_com(0, 0)) << "\" ixy=\"" << Num(I_com(0, 1)) << "\" ixz=\""
    << Num(I_com(0, 2)) << "\" iyy=\"" << Num(I_com(1, 1)) << "\" iyz=\"" << Num(I_com(1, 2))
    << "\" izz=\"" << Num(I_com(2, 2)) << "\"/>\n"
    << "    </inertial>\n"
    << "  </link>\n";
  return s.str();
}
/// A link with no <inertial>: a massless frame.
inline std::string FrameLinkXml(const std::string& name) {
  return "  <link name=\"" + name + "\"/>\n";
}
inline std::string JointXml(const std::string& name, const std::string& type,
                            const std::string& parent, const std::string& child,
                            const Vec3& xyz, const Vec3& rpy, const Vec3& axis = Vec3::UnitZ()) {
  std::ostringstream s;
  s << "  <joint name=\"" << name << "\" type=\"" << type << "\">\n"
    << "    <origin xyz=\"" << Xyz(xyz) << "\" rpy=\"" << Xyz(rpy) << "\"/>\n"
    << "    <parent link=\"" << parent << "\"/>\n"
    << "    <child link=\"" << child << "\"/>\n";
  if (type != "fixed") {
    s << "    <axis xyz=\"" << Xyz(axis) << "\"/>\n";
  }
  if (type == "revolute" || type == "prismatic") {
    s << "    <limit lower=\"-10\" upper=\"10\" effort=\"100\" velocity=\"10\"/>\n";
  }
  s << "  </joint>\n";
  return s.str();
}
inline std::string RobotXml(const std::string& name, const std::string& body) {
  return "<?xml version=\"1.0\"?>\n<robot name=\"" + name + "\">\n" + body + "</robot>\n";
}

/// A valid rotational inertia: diagonal (triangle inequality holds) plus small products.
inline Mat3 InertiaTensor(double ixx, double iyy, double izz, double ixy = 0.0, double ixz = 0.0,
                          double iyz = 0.0) {
  Mat3 I;
  I << ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz;
  return I;
}

/// How one rigid body moves relative to the base; everything in base coordinates.
struct RelativeMotion {
  double mass = 0.0;
  Vec3 com = Vec3::Zero();      ///< COM position
  Vec3 com_vel = Vec3::Zero();  ///< (d/dt as seen in the base) of com
  Vec3 com_acc = Vec3::Zero();  ///< (d2/dt2 as seen in the base) of com
  Mat3 I_com = Mat3::Zero();    ///< rotational inertia about the COM, base axes
  Vec3 w_rel = Vec3::Zero();    ///< angular velocity relative to the base
  Vec3 dw_rel = Vec3::Zero();   ///< (d/dt as seen in the base) of w_rel
};

/// Newton-Euler in an inertial frame, independent of the core's spatial algebra: the wrench
/// [f; n about point P], base coordinates, that everything except gravity must exert on the
/// body so that it moves as described while the base moves as `base` says.
///   a_com - g = a_base - g + dw x c + w x (w x c) + 2 w x c' + c''   (Coriolis theorem)
///   w_body = w + w_rel,  dw_body = dw + w_rel' + w x w_rel
///   f = m (a_com - g),  n_P = I dw_body + w_body x I w_body + (c - P) x f
inline Vec6 RequiredWrench(const RelativeMotion& b, const BaseMotion& base, const Vec3& P) {
  const Vec3& w = base.angular_velocity;
  const Vec3& dw = base.angular_acceleration;
  const Vec3 acc = base.proper_acceleration + dw.cross(b.com) + w.cross(w.cross(b.com)) +
                   2.0 * w.cross(b.com_vel) + b.com_acc;
  const Vec3 wb = w + b.w_rel;
  const Vec3 dwb = dw + b.dw_rel + w.cross(b.w_rel);
  Vec6 out;
  out.head<3>() = b.mass * acc;
  out.tail<3>() = b.I_com * dwb + wb.cross(b.I_com * wb) + (b.com - P).cross(Vec3(out.head<3>()));
  return out;
}

/// A body rigidly attached to the base (no relative motion).
inline RelativeMotion OnBase(double mass, const Vec3& com, const Mat3& I_com) {
  RelativeMotion b;
  b.mass = mass;
  b.com = com;
  b.I_com = I_com;
  return b;
}

/// A body turning about a base-fixed axis (unit u through point o) at angle rate dq, ddq;
/// r = com - o and R_body_rot = orientation of the body's inertia (base axes), both at this q.
inline RelativeMotion TurningAbout(double mass, const Vec3& o, const Vec3& u, const Vec3& r,
                                   const Mat3& I_com_base, double dq, double ddq) {
  RelativeMotion b;
  b.mass = mass;
  b.com = o + r;
  b.I_com = I_com_base;
  b.w_rel = dq * u;
  b.dw_rel = ddq * u;
  b.com_vel = b.w_rel.cross(r);
  b.com_acc = b.dw_rel.cross(r) + b.w_rel.cross(b.w_rel.cross(r));
  return b;
}

}  // namespace wbe::core::test
