/// Pinocchio (PyPI wheel `pin`) on the same workload as wbe_bench_core: iCubGenova04 with a
/// free-flyer root joint (Pinocchio merges fixed joints, giving 33 bodies like wbe's model with
/// no F/T sensor selected), the same q, dq, ddq and base motion (bench_inputs.hpp).
///
/// Before timing, a cross-check (not a timing): wbe's Rnea torques and base wrench, frame pose,
/// frame Jacobian and mass matrix against Pinocchio's, joint by joint matched by name, on a fixed
/// base with gravity and on the floating base. wbe's numbers come from running
/// `wbe_bench_core --dump_reference=...` (a separate process: see wbe_reference.hpp), which also
/// says which URDF to load. `--crosscheck_only` runs just the check and exits non-zero when a
/// difference exceeds the tolerance; `--wbe_bench_core=PATH` overrides the program's path.
///
/// Built with Pinocchio's headers but never with -march: the wheel's library is built for plain
/// x86-64, and Eigen's alignment must agree with it (see bench/CMakeLists.txt).

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "bench_inputs.hpp"
#include "pinocchio/algorithm/crba.hpp"
#include "pinocchio/algorithm/frames.hpp"
#include "pinocchio/algorithm/kinematics.hpp"
#include "pinocchio/algorithm/rnea.hpp"
#include "pinocchio/multibody.hpp"
#include "pinocchio/parsers/urdf.hpp"
#include "wbe_reference.hpp"

namespace {

using wbe::bench::BaseInput;
using wbe::bench::JointInput;
using wbe::bench::JointRange;

/// A Pinocchio model with its inputs.
struct PinSetup {
  std::string urdf;
  bool floating = true;
  pinocchio::Model model;
  Eigen::VectorXd q, v, a;
  pinocchio::FrameIndex frame = 0;
  std::map<std::string, JointInput> inputs;
  BaseInput base;
};

/// First joint index that is a URDF joint (after the universe, and the free flyer if any).
int FirstUrdfJoint(const PinSetup& s) { return s.floating ? 2 : 1; }

/// Setup: parses the URDF with Pinocchio and draws the inputs from Pinocchio's own joint limits,
/// exactly as wbe_bench_core draws them from wbe's (bench_inputs.hpp).
PinSetup MakeSetup(const std::string& urdf, bool floating) {
  PinSetup s;
  s.urdf = urdf;
  s.floating = floating;
  if (floating) {
    pinocchio::urdf::buildModel(s.urdf, pinocchio::JointModelFreeFlyer(), s.model);
  } else {
    pinocchio::urdf::buildModel(s.urdf, s.model);
  }
  std::vector<JointRange> ranges;
  for (int j = FirstUrdfJoint(s); j < s.model.njoints; ++j) {
    if (s.model.nqs[j] != 1 || s.model.nvs[j] != 1) {
      throw std::runtime_error("pinocchio joint '" + s.model.names[j] + "' is not 1-dof");
    }
    const int iq = s.model.idx_qs[j];
    ranges.push_back(
        {s.model.names[j], s.model.lowerPositionLimit[iq], s.model.upperPositionLimit[iq]});
  }
  s.inputs = wbe::bench::MakeJointInputs(ranges);
  if (floating) {
    s.base = wbe::bench::MakeBaseInput();
  }
  s.q = Eigen::VectorXd::Zero(s.model.nq);
  s.v = Eigen::VectorXd::Zero(s.model.nv);
  s.a = Eigen::VectorXd::Zero(s.model.nv);
  if (floating) {
    // Free flyer: q = [position; quaternion xyzw]; v and a are the base's twist and its time
    // derivative in base coordinates. The linear velocity is zero as wbe assumes, so a's linear
    // part is the classical acceleration of the base origin; Pinocchio adds gravity itself
    // (model.gravity, world -z), where wbe takes the proper acceleration a - g in base axes.
    for (int i = 0; i < 4; ++i) {
      s.q[3 + i] = s.base.quat_xyzw[static_cast<std::size_t>(i)];
    }
    for (int i = 0; i < 3; ++i) {
      const auto k = static_cast<std::size_t>(i);
      s.v[3 + i] = s.base.angular_velocity[k];
      s.a[i] = s.base.linear_acceleration[k];
      s.a[3 + i] = s.base.angular_acceleration[k];
    }
  }
  for (int j = FirstUrdfJoint(s); j < s.model.njoints; ++j) {
    const JointInput& in = s.inputs.at(s.model.names[j]);
    s.q[s.model.idx_qs[j]] = in.q;
    s.v[s.model.idx_vs[j]] = in.dq;
    s.a[s.model.idx_vs[j]] = in.ddq;
  }
  if (!s.model.existFrame(wbe::bench::kJacobianFrame)) {
    throw std::runtime_error(std::string("pinocchio model has no frame '") +
                             wbe::bench::kJacobianFrame + "'");
  }
  s.frame = s.model.getFrameId(wbe::bench::kJacobianFrame);
  return s;
}

/// Runs `<wbe_bench_core> --dump_reference=<which>` and parses its output.
wbe::bench::WbeReference RunWbeReference(const std::string& exe, const char* which) {
  if (exe.find('\'') != std::string::npos) {
    throw std::runtime_error("wbe_bench_core path contains a quote: " + exe);
  }
  const std::string command = "'" + exe + "' --dump_reference=" + which;
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(command.c_str(), "r"), pclose);
  if (!pipe) {
    throw std::runtime_error("cannot run " + command);
  }
  std::string text;
  char buffer[4096];
  std::size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof buffer, pipe.get())) > 0) {
    text.append(buffer, n);
  }
  const int status = pclose(pipe.release());
  if (status != 0) {
    throw std::runtime_error(command + " failed (status " + std::to_string(status) + ")");
  }
  std::istringstream in(text);
  return wbe::bench::ReadReference(in);
}

std::string& UrdfPath() {
  static std::string path;
  return path;
}

/// The timed model (floating base), built on first use from the URDF wbe resolved.
const PinSetup& FloatingSetup() {
  static const PinSetup setup = MakeSetup(UrdfPath(), true);
  return setup;
}

// --- cross-check ---------------------------------------------------------------------------

struct MaxDiff {
  double value = 0.0;
  double scale = 0.0;  ///< max |reference| over the compared entries
  std::string where;
  void Add(double pin, double wbe, const std::string& label) {
    scale = std::max(scale, std::abs(pin));
    const double d = std::abs(pin - wbe);
    if (!(d <= value)) {  // also catches NaN
      value = d;
      where = label + " (pinocchio " + std::to_string(pin) + ", wbe " + std::to_string(wbe) + ")";
    }
  }
};

constexpr double kTolerance = 1e-9;

bool Report(const char* what, const MaxDiff& diff) {
  const bool ok = diff.value <= kTolerance;
  std::printf("  %-28s max |diff| = %.3e  (max |value| %.3e)%s%s\n", what, diff.value, diff.scale,
              ok ? "" : "  MISMATCH at ", ok ? "" : diff.where.c_str());
  return ok;
}

bool CrossCheck(const PinSetup& s, const wbe::bench::WbeReference& ref) {
  std::printf(
      "Cross-check, %s base: pinocchio njoints %d (nbodies %d), nq %d, nv %d; "
      "wbe nbodies %d, nq %d\n",
      s.floating ? "floating" : "fixed", s.model.njoints, s.model.nbodies, s.model.nq, s.model.nv,
      ref.nbodies, ref.nq);
  bool ok = true;

  if (ref.floating != s.floating || ref.urdf != s.urdf) {
    std::printf("  MISMATCH: wbe's reference is for a %s base on %s\n",
                ref.floating ? "floating" : "fixed", ref.urdf.c_str());
    return false;
  }
  std::map<std::string, const wbe::bench::WbeReference::JointRow*> rows;
  for (const wbe::bench::WbeReference::JointRow& row : ref.joints) {
    rows[row.range.name] = &row;
  }
  std::set<std::string> pin_names;
  for (int j = FirstUrdfJoint(s); j < s.model.njoints; ++j) {
    pin_names.insert(s.model.names[j]);
  }
  std::set<std::string> wbe_names;
  for (const auto& [name, row] : rows) {
    wbe_names.insert(name);
  }
  if (pin_names != wbe_names) {
    std::printf("  MISMATCH: the two models have different moving joints\n");
    return false;
  }
  // Both sides drew their inputs from their own parse of the joint limits: they must agree
  // bit for bit, or the comparison below would not be like for like.
  int input_mismatches = 0;
  for (const auto& [name, in] : s.inputs) {
    const JointInput& w = rows.at(name)->input;
    if (in.q != w.q || in.dq != w.dq || in.ddq != w.ddq) {
      std::printf("  MISMATCH: inputs differ for joint '%s' (limits parsed differently?)\n",
                  name.c_str());
      ++input_mismatches;
    }
  }
  if (s.floating && (s.base.quat_xyzw != ref.base.quat_xyzw ||
                     s.base.angular_velocity != ref.base.angular_velocity ||
                     s.base.angular_acceleration != ref.base.angular_acceleration ||
                     s.base.linear_acceleration != ref.base.linear_acceleration)) {
    std::printf("  MISMATCH: base inputs differ\n");
    ++input_mismatches;
  }
  if (input_mismatches > 0) {
    return false;
  }
  std::printf("  inputs                       identical (q, dq, ddq%s)\n",
              s.floating ? ", base motion" : "");
  // Pinocchio's bodies, one per joint: with a free flyer the base is joint 1's body; with a
  // fixed root it is merged into the universe (joint 0). wbe's base is always body 0.
  const int pin_bodies = s.floating ? s.model.njoints - 1 : s.model.njoints;
  if (pin_bodies != ref.nbodies) {
    std::printf("  MISMATCH: pinocchio has %d bodies with the base, wbe %d\n", pin_bodies,
                ref.nbodies);
    ok = false;
  }

  pinocchio::Data data(s.model);
  pinocchio::rnea(s.model, data, s.q, s.v, s.a);
  MaxDiff tau;
  for (int j = FirstUrdfJoint(s); j < s.model.njoints; ++j) {
    const std::string& name = s.model.names[j];
    tau.Add(data.tau[s.model.idx_vs[j]], rows.at(name)->tau, "joint '" + name + "'");
  }
  ok &= Report("Rnea joint torques [N m]", tau);
  if (s.floating) {
    MaxDiff wrench;
    for (int i = 0; i < 6; ++i) {
      wrench.Add(data.tau[i], ref.base_wrench[static_cast<std::size_t>(i)],
                 "base wrench[" + std::to_string(i) + "]");
    }
    ok &= Report("Rnea base wrench [N, N m]", wrench);
  }

  pinocchio::forwardKinematics(s.model, data, s.q);
  pinocchio::updateFramePlacements(s.model, data);
  const pinocchio::SE3 X_world_base = s.floating ? data.oMi[1] : pinocchio::SE3::Identity();
  const pinocchio::SE3 X_base_frame = X_world_base.actInv(data.oMf[s.frame]);
  MaxDiff pose;
  for (int r = 0; r < 3; ++r) {
    pose.Add(X_base_frame.translation()[r], ref.p_base_frame[static_cast<std::size_t>(r)],
             "p[" + std::to_string(r) + "]");
    for (int c = 0; c < 3; ++c) {
      pose.Add(X_base_frame.rotation()(r, c), ref.R_base_frame[static_cast<std::size_t>(3 * r + c)],
               "R(" + std::to_string(r) + "," + std::to_string(c) + ")");
    }
  }
  ok &= Report("frame pose in base", pose);

  pinocchio::Data::Matrix6x J = pinocchio::Data::Matrix6x::Zero(6, s.model.nv);
  pinocchio::computeFrameJacobian(s.model, data, s.q, s.frame, pinocchio::LOCAL, J);
  MaxDiff jac;
  for (int j = FirstUrdfJoint(s); j < s.model.njoints; ++j) {
    const std::string& name = s.model.names[j];
    const std::array<double, 6>& column = rows.at(name)->jacobian;
    for (int i = 0; i < 6; ++i) {
      jac.Add(J(i, s.model.idx_vs[j]), column[static_cast<std::size_t>(i)],
              "joint '" + name + "' row " + std::to_string(i));
    }
  }
  ok &= Report("frame Jacobian (local)", jac);

  pinocchio::crba(s.model, data, s.q);
  Eigen::MatrixXd M = data.M;
  M.triangularView<Eigen::StrictlyLower>() = M.transpose().triangularView<Eigen::StrictlyLower>();
  // Pinocchio velocity index -> wbe nu index (base block first in both).
  std::map<std::string, int> wbe_index;
  for (std::size_t j = 0; j < ref.joints.size(); ++j) {
    wbe_index[ref.joints[j].range.name] = 6 + static_cast<int>(j);
  }
  std::vector<int> to_wbe(static_cast<std::size_t>(s.model.nv), -1);
  std::vector<std::string> label(static_cast<std::size_t>(s.model.nv));
  if (s.floating) {
    for (int i = 0; i < 6; ++i) {
      to_wbe[static_cast<std::size_t>(i)] = i;
      label[static_cast<std::size_t>(i)] = "base[" + std::to_string(i) + "]";
    }
  }
  for (int j = FirstUrdfJoint(s); j < s.model.njoints; ++j) {
    to_wbe[static_cast<std::size_t>(s.model.idx_vs[j])] = wbe_index.at(s.model.names[j]);
    label[static_cast<std::size_t>(s.model.idx_vs[j])] = s.model.names[j];
  }
  const int n_wbe = 6 + ref.nq;
  MaxDiff mass;
  for (int r = 0; r < s.model.nv; ++r) {
    for (int c = 0; c < s.model.nv; ++c) {
      const int wr = to_wbe[static_cast<std::size_t>(r)];
      const int wc = to_wbe[static_cast<std::size_t>(c)];
      mass.Add(M(r, c), ref.mass_matrix[static_cast<std::size_t>(wr * n_wbe + wc)],
               "M(" + label[static_cast<std::size_t>(r)] + ", " +
                   label[static_cast<std::size_t>(c)] + ")");
    }
  }
  ok &= Report(s.floating ? "Crba mass matrix" : "Crba mass matrix (joint block)", mass);
  return ok;
}

// --- timings -------------------------------------------------------------------------------

void BM_PinocchioRnea(benchmark::State& state) {
  const PinSetup& s = FloatingSetup();
  pinocchio::Data data(s.model);
  for (auto _ : state) {
    pinocchio::rnea(s.model, data, s.q, s.v, s.a);
    benchmark::DoNotOptimize(data.tau.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_PinocchioRnea)->Name("Pinocchio/Rnea");

void BM_PinocchioForwardKinematics(benchmark::State& state) {
  const PinSetup& s = FloatingSetup();
  pinocchio::Data data(s.model);
  for (auto _ : state) {
    pinocchio::forwardKinematics(s.model, data, s.q, s.v, s.a);
    benchmark::DoNotOptimize(data.a.back().toVector().data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_PinocchioForwardKinematics)->Name("Pinocchio/ForwardKinematics");

void BM_PinocchioForwardKinematicsPositions(benchmark::State& state) {
  const PinSetup& s = FloatingSetup();
  pinocchio::Data data(s.model);
  for (auto _ : state) {
    pinocchio::forwardKinematics(s.model, data, s.q);
    benchmark::DoNotOptimize(data.oMi.back().translation().data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_PinocchioForwardKinematicsPositions)->Name("Pinocchio/ForwardKinematicsPositions");

/// computeFrameJacobian(q) runs its own kinematics over the frame's supporting joints only (not
/// the whole tree), then fills the Jacobian: compare with wbe's FkPositionsAndFrameJacobian.
void BM_PinocchioFrameJacobian(benchmark::State& state) {
  const PinSetup& s = FloatingSetup();
  pinocchio::Data data(s.model);
  pinocchio::Data::Matrix6x J = pinocchio::Data::Matrix6x::Zero(6, s.model.nv);
  for (auto _ : state) {
    pinocchio::computeFrameJacobian(s.model, data, s.q, s.frame, pinocchio::LOCAL, J);
    benchmark::DoNotOptimize(J.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_PinocchioFrameJacobian)->Name("Pinocchio/FkPositionsAndFrameJacobian");

/// Pinocchio fills the upper triangle only.
void BM_PinocchioCrba(benchmark::State& state) {
  const PinSetup& s = FloatingSetup();
  pinocchio::Data data(s.model);
  for (auto _ : state) {
    pinocchio::crba(s.model, data, s.q);
    benchmark::DoNotOptimize(data.M.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_PinocchioCrba)->Name("Pinocchio/Crba");

}  // namespace

int main(int argc, char** argv) {
  bool crosscheck_only = false;
  std::string wbe_exe = WBE_BENCH_CORE_EXE;
  constexpr std::string_view kExeFlag = "--wbe_bench_core=";
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg == "--crosscheck_only") {
      crosscheck_only = true;
    } else if (arg.starts_with(kExeFlag)) {
      wbe_exe = std::string(arg.substr(kExeFlag.size()));
    } else {
      args.push_back(argv[i]);
    }
  }
  bool ok = true;
  try {
    const wbe::bench::WbeReference fixed = RunWbeReference(wbe_exe, "fixed");
    const wbe::bench::WbeReference floating = RunWbeReference(wbe_exe, "floating");
    UrdfPath() = floating.urdf;
    std::printf("Pinocchio %s, robot %s (%s)\n", PINOCCHIO_VERSION, wbe::bench::kRobot,
                UrdfPath().c_str());
    ok &= CrossCheck(MakeSetup(UrdfPath(), false), fixed);
    ok &= CrossCheck(FloatingSetup(), floating);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  std::printf("Cross-check: %s (tolerance %.0e)\n", ok ? "PASS" : "FAIL", kTolerance);
  std::fflush(stdout);
  if (crosscheck_only) {
    return ok ? 0 : 2;
  }
  int bench_argc = static_cast<int>(args.size());
  benchmark::Initialize(&bench_argc, args.data());
  if (benchmark::ReportUnrecognizedArguments(bench_argc, args.data())) {
    return 1;
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return ok ? 0 : 2;
}
