/// `wbe experiment torque_tracking` and `stiffness` (Fig. 8-10, Table I): joint impedance on the
/// right arm under pushes (docs/experiments.md).

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "service/experiment_analysis.hpp"
#include "service/experiment_common.hpp"
#include "wbe/sim/simulation.hpp"

namespace wbe::service::experiment {

namespace {

const std::vector<std::string>& kArmJoints = ArmJoints();
/// The paper's stiffness pose q_d = [-30, 37, 6, 73] deg.
const std::vector<double> kStiffnessPoseDeg = {-30.0, 37.0, 6.0, 73.0};
/// Each push's data point: the mean over the last this many seconds of its plateau.
constexpr double kPlateauAverage = 1.0;  // [s]

// --- impedance runs (Fig. 8-10, Table I) -----------------------------------------------------

/// A push at the right hand, in world axes, trapezoidal.
sim::Push HandPush(const core::Vec3& force, double start, double ramp, double hold) {
  sim::Push p;
  p.frame = {"r_hand", "<wbe experiment>"};
  p.force = force;
  p.world_axes = true;
  p.start = start;
  p.ramp = ramp;
  p.duration = hold;
  return p;
}

std::vector<std::pair<std::string, double>> StiffnessPose() {
  std::vector<std::pair<std::string, double>> pose;
  for (std::size_t i = 0; i < kArmJoints.size(); ++i) {
    pose.emplace_back(kArmJoints[i], kStiffnessPoseDeg[i] * kDeg);
  }
  pose.emplace_back("l_shoulder_pitch", -30.0 * kDeg);
  pose.emplace_back("l_shoulder_roll", 37.0 * kDeg);
  pose.emplace_back("l_elbow", 73.0 * kDeg);
  return pose;
}

/// The push directions (world axes): every joint of the four sees torques of both signs and
/// several sizes.
std::vector<core::Vec3> PushDirections() {
  return {core::Vec3(1, 0, 0),  core::Vec3(0, 0, -1), core::Vec3(0, 1, 0),
          core::Vec3(-1, 0, 0), core::Vec3(0, 0, 1),  core::Vec3(0, -1, 0),
          core::Vec3(1, 0, -1).normalized(), core::Vec3(0, 1, 1).normalized(),
          core::Vec3(-1, -1, 0).normalized(), core::Vec3(1, 1, 1).normalized()};
}

struct PushPoint {
  int push = 0;
  std::vector<double> displacement, torque, torque_truth;  ///< per joint, plateau means
};

struct ImpedanceRun {
  std::vector<PushPoint> points;
  std::vector<double> t;
  std::vector<std::vector<double>> tau_d, tau_est, tau_truth, q;  ///< [joint][sample]
};

/// k_d on the four joints at q_d, `pushes` pushes of magnitude scale (k_d / 0.6) * size N.
ImpedanceRun RunImpedance(const Context& c, double kd, int pushes, double hold, bool log,
                          std::uint64_t seed) {
  const double ramp = 0.3, gap = 0.4;
  RigSetup setup;
  setup.name = "impedance_kd" + std::to_string(kd);
  setup.seed = seed;
  setup.pose = StiffnessPose();
  setup.control_arm = true;
  const std::vector<double> sizes = {1.0, 0.5, 0.8, 0.35, 0.65};
  const auto directions = PushDirections();
  double t0 = 0.5;
  std::vector<std::pair<double, double>> windows;  // plateau averaging windows
  for (int p = 0; p < pushes; ++p) {
    const double magnitude = 1.2 * (kd / 0.6) * sizes[p % sizes.size()];  // [N]
    setup.pushes.push_back(HandPush(magnitude * directions[p % directions.size()], t0, ramp, hold));
    windows.emplace_back(t0 + ramp + hold - kPlateauAverage, t0 + ramp + hold);
    t0 += 2.0 * ramp + hold + gap;
  }
  setup.duration = t0;
  const std::unique_ptr<Rig> rig_owner = MakeRig(c, setup);
  Rig& rig = *rig_owner;
  std::vector<double> qd(kArmJoints.size()), kds(kArmJoints.size(), kd);
  for (std::size_t i = 0; i < qd.size(); ++i) {
    qd[i] = kStiffnessPoseDeg[i] * kDeg;
  }
  rig.SetImpedance(kds, qd);
  const core::Model& model = *c.model;
  const int n = static_cast<int>(kArmJoints.size());
  std::vector<core::JointIndex> joints;
  for (const std::string& j : kArmJoints) {
    joints.push_back(model.JointIndexOf(j));
  }
  ImpedanceRun run;
  run.tau_d.resize(n);
  run.tau_est.resize(n);
  run.tau_truth.resize(n);
  run.q.resize(n);
  std::vector<PushPoint> acc(windows.size());
  std::vector<int> count(windows.size(), 0);
  for (auto& a : acc) {
    a.displacement.assign(n, 0.0);
    a.torque.assign(n, 0.0);
    a.torque_truth.assign(n, 0.0);
  }
  while (!rig.sim().done()) {
    rig.Step();
    const sim::SimSample& s = rig.sim().sample();
    const core::VecX& tau_e = rig.external_torques();
    const core::VecX& tau_true = rig.sim().truth().tau_external;
    if (log && s.step % 5 == 0) {
      run.t.push_back(s.t);
      for (int i = 0; i < n; ++i) {
        run.tau_d[i].push_back(rig.tau_desired()[i]);
        run.tau_est[i].push_back(tau_e[joints[i]]);
        run.tau_truth[i].push_back(tau_true[joints[i]]);
        run.q[i].push_back(s.q[joints[i]]);
      }
    }
    for (std::size_t w = 0; w < windows.size(); ++w) {
      if (s.t >= windows[w].first && s.t < windows[w].second) {
        for (int i = 0; i < n; ++i) {
          acc[w].displacement[i] += s.q[joints[i]] - qd[i];
          acc[w].torque[i] += tau_e[joints[i]];
          acc[w].torque_truth[i] += tau_true[joints[i]];
        }
        ++count[w];
      }
    }
  }
  for (std::size_t w = 0; w < windows.size(); ++w) {
    for (int i = 0; i < n; ++i) {
      acc[w].displacement[i] /= count[w];
      acc[w].torque[i] /= count[w];
      acc[w].torque_truth[i] /= count[w];
    }
    acc[w].push = static_cast<int>(w);
    run.points.push_back(acc[w]);
  }
  return run;
}


}  // namespace

ordered_json TorqueTracking(const Context& c, const ExperimentOptions& o) {
  const double kd = 0.6;
  const int pushes = o.pushes > 0 ? o.pushes : (o.quick ? 3 : 8);
  const ImpedanceRun run = RunImpedance(c, kd, pushes, o.quick ? 1.5 : 2.0, true, 1);
  std::ofstream f = OpenCsv(o.out / "torque_tracking.csv");
  f << "t_s";
  for (const std::string& j : kArmJoints) {
    f << ',' << j << "_tau_desired_nm," << j << "_tau_ext_nm," << j << "_tau_ext_truth_nm," << j
      << "_q_rad";
  }
  f << '\n';
  const int n = static_cast<int>(kArmJoints.size());
  for (std::size_t k = 0; k < run.t.size(); ++k) {
    f << run.t[k];
    for (int i = 0; i < n; ++i) {
      f << ',' << run.tau_d[i][k] << ',' << run.tau_est[i][k] << ',' << run.tau_truth[i][k] << ','
        << run.q[i][k];
    }
    f << '\n';
  }
  ordered_json summary;
  summary["experiment"] = "torque_tracking";
  summary["stiffness_nm_per_rad"] = kd;
  summary["q_desired_deg"] = kStiffnessPoseDeg;
  ordered_json joints = ordered_json::object();
  for (int i = 0; i < n; ++i) {
    double e2 = 0.0, r2 = 0.0, est2 = 0.0;
    for (std::size_t k = 0; k < run.t.size(); ++k) {
      e2 += std::pow(run.tau_est[i][k] - run.tau_d[i][k], 2);
      r2 += std::pow(run.tau_d[i][k], 2);
      est2 += std::pow(run.tau_est[i][k] - run.tau_truth[i][k], 2);
    }
    const auto m = static_cast<double>(run.t.size());
    joints[kArmJoints[i]] = {{"rms_error_nm", std::sqrt(e2 / m)},
                             {"rms_tau_desired_nm", std::sqrt(r2 / m)},
                             {"rms_estimate_error_nm", std::sqrt(est2 / m)}};
  }
  summary["joints"] = joints;
  return summary;
}

ordered_json Stiffness(const Context& c, const ExperimentOptions& o) {
  std::vector<double> kds = o.stiffness;
  if (kds.empty()) {
    kds = o.quick ? std::vector<double>{0.3} : std::vector<double>{0.1, 0.3, 0.6};
  }
  const int pushes = o.pushes > 0 ? o.pushes : (o.quick ? 8 : 10);
  const double hold = o.quick ? 5.0 : 6.0;
  std::ofstream points = OpenCsv(o.out / "stiffness_points.csv");
  points << "kd_nm_per_rad,push,joint,displacement_rad,tau_ext_nm,tau_ext_truth_nm\n";
  std::ofstream fits = OpenCsv(o.out / "stiffness_fit.csv");
  fits << "kd_nm_per_rad,joint,k_measured,ci_low,ci_high,intercept_nm,k_truth\n";
  ordered_json table = ordered_json::array();
  std::ostringstream text;
  text << "Table I (simulated): measured stiffness k [N m/rad], 95% CI in brackets\n";
  text << std::left << std::setw(18) << "joint";
  for (double kd : kds) {
    text << std::setw(30) << ("k_d = " + std::to_string(kd).substr(0, 4));
  }
  text << '\n';
  std::vector<std::vector<LineFit>> all(kArmJoints.size());
  for (double kd : kds) {
    const ImpedanceRun run = RunImpedance(c, kd, pushes, hold, false, 1);
    ordered_json entry;
    entry["kd"] = kd;
    ordered_json joints = ordered_json::object();
    for (std::size_t i = 0; i < kArmJoints.size(); ++i) {
      std::vector<double> x, y, yt;
      for (const PushPoint& p : run.points) {
        x.push_back(p.displacement[i]);
        y.push_back(p.torque[i]);
        yt.push_back(p.torque_truth[i]);
        points << kd << ',' << p.push << ',' << kArmJoints[i] << ',' << p.displacement[i] << ','
               << p.torque[i] << ',' << p.torque_truth[i] << '\n';
      }
      const LineFit fit = FitLine(x, y);
      const LineFit fit_truth = FitLine(x, yt);
      all[i].push_back(fit);
      fits << kd << ',' << kArmJoints[i] << ',' << fit.slope << ',' << fit.ci_low << ','
           << fit.ci_high << ',' << fit.intercept << ',' << fit_truth.slope << '\n';
      joints[kArmJoints[i]] = {{"k_measured", fit.slope},
                               {"ci_low", fit.ci_low},
                               {"ci_high", fit.ci_high},
                               {"relative_error", fit.slope / kd - 1.0},
                               {"k_from_truth", fit_truth.slope},
                               {"points", fit.n}};
    }
    entry["joints"] = joints;
    table.push_back(entry);
  }
  for (std::size_t i = 0; i < kArmJoints.size(); ++i) {
    text << std::setw(18) << kArmJoints[i];
    for (const LineFit& fit : all[i]) {
      std::ostringstream cell;
      cell << std::fixed << std::setprecision(4) << fit.slope << " [" << fit.ci_low << ", "
           << fit.ci_high << "]";
      text << std::setw(30) << cell.str();
    }
    text << '\n';
  }
  std::cout << text.str();
  std::ofstream(o.out / "stiffness_table.txt") << text.str();
  ordered_json summary;
  summary["experiment"] = "stiffness";
  summary["q_desired_deg"] = kStiffnessPoseDeg;
  summary["pushes_per_kd"] = pushes;
  summary["stiffness"] = table;
  return summary;
}

}  // namespace wbe::service::experiment
