#pragma once
/// wbe's results on the benchmark inputs, for the Pinocchio cross-check.
///
/// wbe_bench_core computes them (`--dump_reference=fixed|floating`) and prints them as text;
/// wbe_bench_pinocchio runs it and parses the text. They are separate processes on purpose: wbe
/// links Debian's urdfdom (liburdfdom_model.so.3.0, headers 1.0.5) and the Pinocchio wheel its
/// own (liburdfdom_model.so.6, headers 3.0.0); in one process the wheel's URDF parser binds to
/// whichever library loaded first, and reads its objects with the other's struct layouts.
/// Plain C++ only (no Eigen, wbe or Pinocchio types).

#include <array>
#include <cstddef>
#include <istream>
#include <limits>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench_inputs.hpp"

namespace wbe::bench {

struct WbeReference {
  std::string urdf;       ///< the file wbe loaded
  bool floating = false;  ///< floating base (else fixed, gravity [0, 0, -kGravity])
  int nbodies = 0;
  int nq = 0;
  struct JointRow {
    JointRange range;
    JointInput input;
    double tau = 0.0;                  ///< Rnea joint torque [N m]
    std::array<double, 6> jacobian{};  ///< kJacobianFrame's local Jacobian column, [v; w]
  };
  std::vector<JointRow> joints;          ///< in wbe's joint order
  BaseInput base;                        ///< the base motion used (floating only)
  std::array<double, 6> base_wrench{};   ///< [f; n] world on base, base coordinates
  std::array<double, 9> R_base_frame{};  ///< kJacobianFrame's orientation in base, row-major
  std::array<double, 3> p_base_frame{};  ///< its origin in base coordinates [m]
  /// Mass matrix, (6 + nq) square, row-major, for nu = [base twist; dq in wbe joint order].
  std::vector<double> mass_matrix;
};

/// Setup: loads `urdf` with no F/T sensor selected and runs ForwardKinematics, FramePose,
/// FrameJacobian(kJacobianFrame, kLocal), Rnea and Crba on the benchmark inputs. Throws
/// std::runtime_error naming the call that failed. (Defined in wbe_reference.cpp.)
WbeReference ComputeWbeReference(const std::string& urdf, bool floating);

namespace reference_detail {
template <std::size_t N>
void Write(std::ostream& out, const char* key, const std::array<double, N>& values) {
  out << key;
  for (double v : values) {
    out << ' ' << v;
  }
  out << '\n';
}
template <std::size_t N>
void Read(std::istream& in, std::array<double, N>* values) {
  for (double& v : *values) {
    in >> v;
  }
}
}  // namespace reference_detail

/// Text form, one record per line, doubles printed so that they read back exactly.
inline void WriteReference(std::ostream& out, const WbeReference& ref) {
  using reference_detail::Write;
  out.precision(std::numeric_limits<double>::max_digits10);
  out << "wbe_reference 1\n";
  out << "urdf " << ref.urdf << '\n';
  out << "floating " << (ref.floating ? 1 : 0) << '\n';
  out << "nbodies " << ref.nbodies << '\n';
  out << "nq " << ref.nq << '\n';
  for (const WbeReference::JointRow& row : ref.joints) {
    out << "joint " << row.range.name << ' ' << row.range.lower << ' ' << row.range.upper << ' '
        << row.input.q << ' ' << row.input.dq << ' ' << row.input.ddq << ' ' << row.tau;
    for (double v : row.jacobian) {
      out << ' ' << v;
    }
    out << '\n';
  }
  Write(out, "base_quat_xyzw", ref.base.quat_xyzw);
  Write(out, "base_angular_velocity", ref.base.angular_velocity);
  Write(out, "base_angular_acceleration", ref.base.angular_acceleration);
  Write(out, "base_linear_acceleration", ref.base.linear_acceleration);
  Write(out, "base_wrench", ref.base_wrench);
  Write(out, "R_base_frame", ref.R_base_frame);
  Write(out, "p_base_frame", ref.p_base_frame);
  out << "mass_matrix";
  for (double v : ref.mass_matrix) {
    out << ' ' << v;
  }
  out << "\nend\n";
}

/// Parses WriteReference's text; throws std::runtime_error naming the bad line.
inline WbeReference ReadReference(std::istream& in) {
  using reference_detail::Read;
  WbeReference ref;
  std::string line;
  bool ended = false;
  bool started = false;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    std::istringstream fields(line);
    std::string key;
    fields >> key;
    if (key.empty()) {
      continue;
    }
    if (!started) {
      if (key != "wbe_reference") {
        continue;  // tolerate anything printed before the record
      }
      started = true;
      continue;
    }
    if (key == "urdf") {
      std::getline(fields >> std::ws, ref.urdf);
    } else if (key == "floating") {
      int f = 0;
      fields >> f;
      ref.floating = f != 0;
    } else if (key == "nbodies") {
      fields >> ref.nbodies;
    } else if (key == "nq") {
      fields >> ref.nq;
    } else if (key == "joint") {
      WbeReference::JointRow row;
      fields >> row.range.name >> row.range.lower >> row.range.upper >> row.input.q >>
          row.input.dq >> row.input.ddq >> row.tau;
      Read(fields, &row.jacobian);
      ref.joints.push_back(row);
    } else if (key == "base_quat_xyzw") {
      Read(fields, &ref.base.quat_xyzw);
    } else if (key == "base_angular_velocity") {
      Read(fields, &ref.base.angular_velocity);
    } else if (key == "base_angular_acceleration") {
      Read(fields, &ref.base.angular_acceleration);
    } else if (key == "base_linear_acceleration") {
      Read(fields, &ref.base.linear_acceleration);
    } else if (key == "base_wrench") {
      Read(fields, &ref.base_wrench);
    } else if (key == "R_base_frame") {
      Read(fields, &ref.R_base_frame);
    } else if (key == "p_base_frame") {
      Read(fields, &ref.p_base_frame);
    } else if (key == "mass_matrix") {
      double v = 0.0;
      while (fields >> v) {
        ref.mass_matrix.push_back(v);
      }
      fields.clear();
    } else if (key == "end") {
      ended = true;
      break;
    } else {
      throw std::runtime_error("wbe reference line " + std::to_string(line_number) +
                               ": unknown record '" + key + "'");
    }
    if (fields.fail()) {
      throw std::runtime_error("wbe reference line " + std::to_string(line_number) +
                               ": malformed '" + key + "' record");
    }
  }
  const auto n = static_cast<std::size_t>(6 + ref.nq);
  if (!ended || ref.urdf.empty() || ref.joints.size() != static_cast<std::size_t>(ref.nq) ||
      ref.mass_matrix.size() != n * n) {
    throw std::runtime_error(
        "wbe reference: incomplete record (" + std::to_string(ref.joints.size()) +
        " joints for nq " + std::to_string(ref.nq) + ", " + std::to_string(ref.mass_matrix.size()) +
        " mass-matrix entries, " + (ended ? "" : "no ") + "end line)");
  }
  return ref;
}

}  // namespace wbe::bench
