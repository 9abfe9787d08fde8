// Short closed-loop runs of `wbe experiment` (service/experiment.hpp, --quick, no plots): the
// numbers in summary.json against the paper's claims and the controllers' design.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include <nlohmann/json.hpp>

#include "service/experiment.hpp"

namespace wbe::service {
namespace {

namespace fs = std::filesystem;

nlohmann::ordered_json RunQuick(const std::string& name, std::vector<double> kd = {}) {
  ExperimentOptions o;
  o.name = name;
  o.out = fs::temp_directory_path() / ("wbe_control_test_" + name);
  o.quick = true;
  o.plot = false;
  o.actuators = (fs::path(WBE_SOURCE_DIR) / "config/actuators.yaml").string();
  o.stiffness = std::move(kd);
  const auto summary = RunExperiment(o);
  // The file is what scripts read: it must hold the same numbers.
  std::ifstream f(o.out / "summary.json");
  EXPECT_TRUE(f.good());
  const auto on_disk = nlohmann::ordered_json::parse(f);
  EXPECT_EQ(on_disk, summary);
  return summary;
}

// Paper Fig. 6: a zero at very low frequency and the first resonance near 5 Hz. The plant's
// elbow spring was set for a peak at 4.75-5 Hz (docs/sim.md); with a 0.49 Hz grid (quick run)
// the peak is within [4, 6]. Below the resonance |P| rises (the zero): a rise of more than
// 10 dB/decade between 1.5 and 3 Hz (a pure s zero gives 20; the resonance adds to it).
TEST(Experiment, IdentifyElbowFindsTheResonance) {
  const auto s = RunQuick("identify_elbow");
  const double f = s["resonance_hz"];
  EXPECT_GE(f, 4.0);
  EXPECT_LE(f, 6.0);
  for (const auto& trial : s["trials"]) {
    EXPECT_GT(trial["low_frequency_slope_db_per_decade"].get<double>(), 10.0);
    // The chirp excites the band: the estimate is trustworthy there.
    EXPECT_GT(trial["min_coherence_1p5_to_12hz"].get<double>(), 0.5);
  }
}

// Paper Fig. 7: the resonance peak of C_w P falls as w falls; the lag at 1 Hz is the filter's,
// atan(1 / w_hz) for the continuous filter, matched by the pre-warped discrete one to well under
// 0.05 deg at 1 Hz (the warp is (2 pi 1 Hz * 1 ms)^2 / 12 ~ 3e-6 relative).
TEST(Experiment, LowpassRegulatorFlattensThePeak) {
  const auto s = RunQuick("lowpass_regulator");
  const auto& per = s["per_omega"];
  ASSERT_EQ(per.size(), 3u);
  double previous = -1e9;
  for (const auto& entry : per) {  // w = 1, 2, 3 Hz: rising w, rising peak
    const double w = entry["omega_hz"];
    const double peak = entry["peak_gain_db"];
    EXPECT_GT(peak, previous) << "w = " << w;
    previous = peak;
    EXPECT_NEAR(entry["phase_lag_at_1hz_deg"].get<double>(),
                std::atan(1.0 / w) * 180.0 / std::numbers::pi, 0.05);
  }
  // and every filtered peak is below the plant's own
  EXPECT_LT(per[2]["peak_gain_db"].get<double>(), s["P_peak_gain_db"].get<double>());
}

// Paper Table I at one k_d, the 10 %: the impedance is exact at equilibrium up to the
// motors' Coulomb friction, whose dead band in tau_ext - tau_d is c N k_d / (a B) per motor
// (docs/experiments.md: ~0.2-0.3 % of k_d per rad of the pushes here), far inside 10 %. The
// estimator is exact to its noise, so the slope fitted on the estimate and on the plant's truth
// agree within 2 %.
TEST(Experiment, StiffnessWithinTenPercent) {
  const auto s = RunQuick("stiffness", {0.3});
  ASSERT_EQ(s["stiffness"].size(), 1u);
  const auto& entry = s["stiffness"][0];
  EXPECT_DOUBLE_EQ(entry["kd"].get<double>(), 0.3);
  ASSERT_EQ(entry["joints"].size(), 4u);
  for (const auto& [joint, fit] : entry["joints"].items()) {
    const double k = fit["k_measured"];
    EXPECT_NEAR(k, 0.3, 0.03) << joint;
    EXPECT_LE(fit["ci_low"].get<double>(), k) << joint;
    EXPECT_GE(fit["ci_high"].get<double>(), k) << joint;
    // The 95 % interval holds k_d, or misses it by less than the friction bias (5 % of k_d).
    EXPECT_LE(fit["ci_low"].get<double>(), 0.3 * 1.05) << joint;
    EXPECT_GE(fit["ci_high"].get<double>(), 0.3 * 0.95) << joint;
    EXPECT_NEAR(k, fit["k_from_truth"].get<double>(), 0.02 * 0.3) << joint;
  }
}

// Paper Fig. 8: tau_ext follows tau_d. The pushes are force steps ramped over 0.3 s; the
// impedance closes on them at the rate a = 8 /s, so tau_d lags by ~1/a = 0.125 s on each ramp and
// the RMS error stays well below the RMS of tau_d itself (< 50 %); the estimate's own error
// (vs the plant's truth) is F/T noise, < 10 % of it.
TEST(Experiment, TorqueTrackingFollowsTheImpedance) {
  const auto s = RunQuick("torque_tracking");
  ASSERT_EQ(s["joints"].size(), 4u);
  for (const auto& [joint, j] : s["joints"].items()) {
    const double rms_d = j["rms_tau_desired_nm"];
    EXPECT_GT(rms_d, 0.005) << joint << ": the pushes must load every joint";
    EXPECT_LT(j["rms_error_nm"].get<double>(), 0.5 * rms_d) << joint;
    EXPECT_LT(j["rms_estimate_error_nm"].get<double>(), 0.1 * rms_d) << joint;
  }
}

TEST(Experiment, UnknownNameAndBadDirectoryAreErrors) {
  ExperimentOptions o;
  o.name = "nope";
  o.out = fs::temp_directory_path() / "wbe_control_test_nope";
  o.plot = false;
  try {
    RunExperiment(o);
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("unknown experiment 'nope'"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("stiffness"), std::string::npos);
  }
  o.name = "stiffness";
  o.out = "/proc/wbe_cannot_be_here";
  EXPECT_THROW(RunExperiment(o), std::runtime_error);
}

}  // namespace
}  // namespace wbe::service
