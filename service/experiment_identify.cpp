/// `wbe experiment identify_elbow` (Fig. 6) and `lowpass_regulator` (Fig. 7): the elbow's
/// frequency response and the regulator of eq. (13) (docs/experiments.md).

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

// --- identification (Fig. 6) -----------------------------------------------------------------

/// The arm pose of the identification (the plant's elbow calibration pose, docs/sim.md).
std::vector<std::pair<std::string, double>> IdentificationPose() {
  return {{"r_shoulder_pitch", -0.5}, {"r_shoulder_roll", 0.4}, {"r_shoulder_yaw", 0.2},
          {"r_elbow", 0.9},           {"l_shoulder_pitch", -0.5}, {"l_shoulder_roll", 0.4},
          {"l_elbow", 0.9}};
}

struct Trial {
  std::uint64_t seed = 1;
  std::vector<double> t, u, tau, tau_truth;
  TransferEstimate P;
};

/// The elbow chirp: u -> tau with tau by eq. (12) from the arm's F/T sensor (F_i = 0).
Trial RunChirp(const Context& c, std::uint64_t seed, double chirp_s, int segment) {
  const core::Model& model = *c.model;
  RigSetup setup;
  setup.name = "identify_elbow";
  setup.seed = seed;
  setup.duration = 0.5 + chirp_s;
  setup.pose = IdentificationPose();
  sim::ProgramEntry chirp;
  chirp.motor = {"r_elbow", setup.name};
  chirp.program.type = sim::Program::Type::kChirp;
  chirp.program.amplitude = 1.0;  // [V]
  chirp.program.frequency = 1.0;
  chirp.program.frequency_end = 13.0;
  chirp.program.start = 0.5;
  chirp.program.duration = chirp_s;
  setup.programs.push_back(chirp);
  const std::unique_ptr<Rig> rig_owner = MakeRig(c, setup);
  Rig& rig = *rig_owner;

  const core::JointIndex elbow = model.JointIndexOf("r_elbow");
  const int motor = rig.sim().actuators()->FindMotor("r_elbow");
  const auto sensor = model.FindSensor("r_arm_ft");
  const auto hand = model.FindFrame("r_hand");
  if (!sensor || !hand || motor < 0) {
    throw std::runtime_error("identify_elbow: the model needs sensor r_arm_ft, frame r_hand and "
                             "motor r_elbow");
  }
  const core::FtSensor& ft = model.sensors()[*sensor];
  if (ft.frame_kind != core::FtFrameKind::kChild ||
      ft.direction != core::FtDirection::kChildToParent || !ft.child_is_tree_child) {
    throw std::runtime_error("identify_elbow: r_arm_ft must read child-to-parent in the child "
                             "frame with the child distal (as iCubGenova04)");
  }
  core::Data data(model);
  core::Mat6X J(6, model.nq());
  Trial trial;
  trial.seed = seed;
  while (!rig.sim().done()) {
    rig.Step();
    const sim::SimSample& s = rig.sim().sample();
    if (s.t < 0.5) {
      continue;
    }
    trial.t.push_back(s.t);
    trial.u.push_back(s.voltage[motor]);
    trial.tau_truth.push_back(rig.sim().truth().tau[elbow]);
    if (rig.over_dds()) {
      // Over DDS: the service's torque at r_elbow (its joint_torques topic), the torque the
      // joint transmits by the model and the sensors (docs/experiments.md, "Over DDS").
      trial.tau.push_back(rig.joint_torques()[elbow]);
      continue;
    }
    // Eq. (12): tau = J_e^T T_e^b H_s^e F_s with F_s the wrench the upper arm exerts on the
    // distal part (minus the child-to-parent reading), moved to the hand, in base axes.
    (void)core::ForwardKinematics(model, &data, s.q);
    const core::Transform X_base_s = core::FramePose(model, data, ft.frame);
    const core::Transform X_base_h = core::FramePose(model, data, *hand);
    const core::Vec6 W_base = X_base_s.ForceToParent(-s.ft[*sensor]);  // about the base origin
    core::Vec6 W_hand;
    W_hand.head<3>() = W_base.head<3>();
    W_hand.tail<3>() = W_base.tail<3>() - X_base_h.p.cross(W_base.head<3>());
    (void)core::FrameJacobian(model, data, *hand, core::JacobianFrame::kBaseAligned, J);
    trial.tau.push_back(J.col(elbow).dot(W_hand));
  }
  trial.P = EstimateTransfer(trial.u, trial.tau, kDt, segment);
  return trial;
}

/// The resonance: the |P| peak between 2 and 12 Hz.
int PeakBin(const TransferEstimate& P, double lo = 2.0, double hi = 12.0) {
  int best = -1;
  for (std::size_t k = 0; k < P.H.size(); ++k) {
    const double f = P.frequency_hz[k];
    if (f >= lo && f <= hi && (best < 0 || std::abs(P.H[k]) > std::abs(P.H[best]))) {
      best = static_cast<int>(k);
    }
  }
  return best;
}

int BinAt(const TransferEstimate& P, double f) {
  int best = 0;
  for (std::size_t k = 0; k < P.H.size(); ++k) {
    if (std::abs(P.frequency_hz[k] - f) < std::abs(P.frequency_hz[best] - f)) {
      best = static_cast<int>(k);
    }
  }
  return best;
}

void WriteBode(const fs::path& file, const std::vector<Trial>& trials) {
  std::ofstream f = OpenCsv(file);
  f << "frequency_hz";
  for (const Trial& t : trials) {
    f << ",seed" << t.seed << "_gain_db,seed" << t.seed << "_phase_deg,seed" << t.seed
      << "_coherence";
  }
  f << '\n';
  const TransferEstimate& P0 = trials.front().P;
  for (std::size_t k = 1; k < P0.H.size() && P0.frequency_hz[k] <= 15.0; ++k) {
    f << P0.frequency_hz[k];
    for (const Trial& t : trials) {
      f << ',' << Db(std::abs(t.P.H[k])) << ',' << PhaseDeg(t.P.H[k]) << ',' << t.P.coherence[k];
    }
    f << '\n';
  }
}

}  // namespace

ordered_json IdentifyElbow(const Context& c, const ExperimentOptions& o) {
  const int seeds = o.quick ? 1 : std::max(1, o.seeds);
  const double chirp_s = o.quick ? 6.0 : 12.0;
  const int segment = o.quick ? 2048 : 4096;
  std::vector<Trial> trials;
  for (int k = 1; k <= seeds; ++k) {
    trials.push_back(RunChirp(c, static_cast<std::uint64_t>(k), chirp_s, segment));
  }
  {
    std::ofstream f = OpenCsv(o.out / "identify_elbow_timeseries.csv");
    f << "t_s,voltage_v,tau_eq12_nm,tau_joint_truth_nm\n";
    const Trial& t = trials.front();
    for (std::size_t i = 0; i < t.t.size(); ++i) {
      f << t.t[i] << ',' << t.u[i] << ',' << t.tau[i] << ',' << t.tau_truth[i] << '\n';
    }
  }
  WriteBode(o.out / "identify_elbow_bode.csv", trials);
  ordered_json summary;
  summary["experiment"] = "identify_elbow";
  summary["input"] = "r_elbow motor voltage, chirp 1 -> 13 Hz, 1 V";
  summary["output"] = c.dds ? "r_elbow joint torque from wbe serve (its joint_torques topic)"
                            : "r_elbow torque by eq. (12) from r_arm_ft (F_i = 0)";
  summary["chirp_s"] = chirp_s;
  summary["segment_samples"] = segment;
  summary["frequency_resolution_hz"] = 1.0 / (segment * kDt);
  ordered_json per_trial = ordered_json::array();
  double sum = 0.0;
  double lo = 1e9, hi = -1e9;
  for (const Trial& t : trials) {
    const int peak = PeakBin(t.P);
    const int b1 = BinAt(t.P, 1.5), b2 = BinAt(t.P, 3.0);
    const double slope = (Db(std::abs(t.P.H[b2])) - Db(std::abs(t.P.H[b1]))) /
                         std::log10(t.P.frequency_hz[b2] / t.P.frequency_hz[b1]);
    double min_coherence = 1.0;
    for (std::size_t k = 0; k < t.P.H.size(); ++k) {
      if (t.P.frequency_hz[k] >= 1.5 && t.P.frequency_hz[k] <= 12.0) {
        min_coherence = std::min(min_coherence, t.P.coherence[k]);
      }
    }
    const double f_peak = t.P.frequency_hz[peak];
    sum += f_peak;
    lo = std::min(lo, f_peak);
    hi = std::max(hi, f_peak);
    per_trial.push_back({{"seed", t.seed},
                         {"resonance_hz", f_peak},
                         {"peak_gain_db", Db(std::abs(t.P.H[peak]))},
                         {"low_frequency_slope_db_per_decade", slope},
                         {"min_coherence_1p5_to_12hz", min_coherence}});
  }
  summary["resonance_hz"] = sum / static_cast<double>(trials.size());
  summary["resonance_hz_range"] = {lo, hi};
  summary["trials"] = per_trial;
  return summary;
}


// --- the low-pass regulator (Fig. 7) ---------------------------------------------------------

ordered_json LowpassRegulator(const Context& c, const ExperimentOptions& o) {
  const Trial trial = RunChirp(c, 1, o.quick ? 6.0 : 12.0, o.quick ? 2048 : 4096);
  const std::vector<double> omegas = {1.0, 2.0, 3.0};
  std::vector<core::FirstOrderLowPass> filters;
  for (double w : omegas) {
    filters.emplace_back(w, 1.0, kDt);  // unit k_p: the shape of C_w P (k_p scales it)
  }
  std::ofstream f = OpenCsv(o.out / "lowpass_regulator_bode.csv");
  f << "frequency_hz,P_gain_db,P_phase_deg";
  for (double w : omegas) {
    f << ",CP_w" << w << "_gain_db,CP_w" << w << "_phase_deg";
  }
  f << '\n';
  const TransferEstimate& P = trial.P;
  for (std::size_t k = 1; k < P.H.size() && P.frequency_hz[k] <= 15.0; ++k) {
    f << P.frequency_hz[k] << ',' << Db(std::abs(P.H[k])) << ',' << PhaseDeg(P.H[k]);
    for (const auto& filter : filters) {
      const std::complex<double> cp = filter.Response(P.frequency_hz[k]) * P.H[k];
      f << ',' << Db(std::abs(cp)) << ',' << PhaseDeg(cp);
    }
    f << '\n';
  }
  ordered_json summary;
  summary["experiment"] = "lowpass_regulator";
  summary["regulator"] = "C_w(s) = k_p w / (s + w), Tustin pre-warped at w, 1 kHz, k_p = 1";
  const int peak = PeakBin(P);
  summary["P_resonance_hz"] = P.frequency_hz[peak];
  summary["P_peak_gain_db"] = Db(std::abs(P.H[peak]));
  const int b1 = BinAt(P, 1.0);
  ordered_json per = ordered_json::array();
  for (std::size_t i = 0; i < omegas.size(); ++i) {
    double best = 0.0;
    double f_best = 0.0;
    for (std::size_t k = 0; k < P.H.size(); ++k) {
      const double fk = P.frequency_hz[k];
      if (fk >= 2.0 && fk <= 12.0) {
        const double g = std::abs(filters[i].Response(fk) * P.H[k]);
        if (g > best) {
          best = g;
          f_best = fk;
        }
      }
    }
    const std::complex<double> c1 = filters[i].Response(1.0);
    per.push_back({{"omega_hz", omegas[i]},
                   {"peak_gain_db", Db(best)},
                   {"peak_frequency_hz", f_best},
                   {"peak_over_1hz_db", Db(best) - Db(std::abs(filters[i].Response(
                                                            P.frequency_hz[b1]) *
                                                        P.H[b1]))},
                   {"phase_lag_at_1hz_deg", -PhaseDeg(c1)},
                   {"gain_at_1hz_db", Db(std::abs(c1))}});
  }
  summary["per_omega"] = per;
  return summary;
}

}  // namespace wbe::service::experiment
