// The causal filters: derivatives from encoder positions and the F/T low-pass. Their transfer
// functions are written out here from docs/estimator.md and compared with the estimator's output.

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <random>

#include "estimator_test_util.hpp"

namespace wbe::core::test {
namespace {

constexpr double kPi = 3.14159265358979323846;

EstimatorOptions DerivativeOptions(double cutoff_hz, double period) {
  EstimatorOptions options = OptionsWithFrames(kFiveContacts);
  options.derivatives = DerivativeSource::kEstimate;
  options.derivative_cutoff_hz = cutoff_hz;
  options.sample_period = period;
  return options;
}

TEST(EstimatorDerivatives, ConstantAccelerationGivesTheDocumentedLag) {
  const Model& model = Icub(4);
  const double T = 0.001;
  const double fc = 50.0;
  Estimator estimator(model, DerivativeOptions(fc, T));
  EstimatorInput in = estimator.MakeInput();
  EstimatorOutput out = estimator.MakeOutput();
  std::mt19937 rng(101);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int n = model.nq();
  const VecX c = VecX::NullaryExpr(n, [&] { return 0.3 * u(rng); });
  const VecX v = VecX::NullaryExpr(n, [&] { return u(rng); });
  const VecX a = VecX::NullaryExpr(n, [&] { return 3.0 * u(rng); });
  // The inputs' own dq/ddq are ignored in this mode: make them obviously wrong.
  in.dq = VecX::Constant(n, 1e6);
  in.ddq = VecX::Constant(n, 1e6);
  const double alpha = 1.0 - std::exp(-2.0 * kPi * fc * T);
  const double lowpass_lag = T * (1.0 - alpha) / alpha;  // a first-order IIR's ramp lag
  for (int k = 0; k <= 400; ++k) {
    const double t = k * T;
    in.t = t;
    in.q = c + v * t + 0.5 * a * t * t;
    ASSERT_EQ(estimator.Estimate(in, &out), Status::kOk);
    if (k == 0) {
      EXPECT_EQ(MaxAbs(out.dq), 0.0);  // starts from rest
      EXPECT_EQ(MaxAbs(out.ddq), 0.0);
    }
    if (k == 400) {
      // dq lags by T/2 (backward difference) + (1 - alpha)/alpha samples (low-pass).
      EXPECT_LT(MaxAbs(out.dq - (v + a * (t - T / 2 - lowpass_lag))), 1e-8);
      EXPECT_LT(MaxAbs(out.ddq - a), 1e-6);
    }
  }
  // The torques use the estimated derivatives: tau + tau_e is the inverse dynamics with them.
  Data data(model);
  VecX tau_id(n);
  ASSERT_EQ(Rnea(model, &data, in.q, out.dq, out.ddq, in.imu, {}, tau_id), Status::kOk);
  EXPECT_LT(MaxAbs(out.joint_torques + out.external_joint_torques - tau_id), 1e-9);
  // ResetFilters restarts from rest.
  estimator.ResetFilters();
  ASSERT_EQ(estimator.Estimate(in, &out), Status::kOk);
  EXPECT_EQ(MaxAbs(out.dq), 0.0);
}

TEST(EstimatorDerivatives, SinusoidAtTheCutoffMatchesTheTransferFunction) {
  const Model& model = Icub(4);
  const double T = 0.001;
  const double fc = 50.0;
  Estimator estimator(model, DerivativeOptions(fc, T));
  EstimatorInput in = estimator.MakeInput();
  EstimatorOutput out = estimator.MakeOutput();
  const double w = 2.0 * kPi * fc;
  const double alpha = 1.0 - std::exp(-2.0 * kPi * fc * T);
  using C = std::complex<double>;
  const C z_inv = std::exp(C(0.0, -w * T));
  const C D = (1.0 - z_inv) / T;                     // backward difference
  const C L = alpha / (1.0 - (1.0 - alpha) * z_inv);  // first-order low-pass
  const C H_dq = D * L;
  const C H_ddq = D * L * D * L;
  const double lag_dq = -std::arg(H_dq / C(0.0, w)) / w;
  const double lag_ddq = -std::arg(H_ddq / C(-w * w, 0.0)) / w;
  std::cout << "[lag] fc = " << fc << " Hz, T = " << T << " s: |H_dq/jw| = "
            << std::abs(H_dq / C(0.0, w)) << ", dq lag " << lag_dq * 1e3
            << " ms; |H_ddq/(jw)^2| = " << std::abs(H_ddq / (w * w)) << ", ddq lag "
            << lag_ddq * 1e3 << " ms\n";
  // docs/estimator.md quotes these figures.
  EXPECT_NEAR(lag_dq, 2.53e-3, 0.01e-3);
  EXPECT_NEAR(lag_ddq, 5.05e-3, 0.02e-3);
  const double amplitude = 0.2;
  const JointIndex j = model.JointIndexOf("l_elbow");
  for (int k = 0; k <= 600; ++k) {
    const double t = k * T;
    in.t = t;
    in.q.setZero();
    in.q[j] = 0.5 + amplitude * std::sin(w * t);
    ASSERT_EQ(estimator.Estimate(in, &out), Status::kOk);
    if (k >= 500) {
      // Steady state: the response to amplitude * Im(e^{jwt}).
      const C phasor = amplitude * std::exp(C(0.0, w * t));
      EXPECT_NEAR(out.dq[j], std::imag(H_dq * phasor), 1e-7 * amplitude * w) << k;
      EXPECT_NEAR(out.ddq[j], std::imag(H_ddq * phasor), 1e-7 * amplitude * w * w) << k;
    }
  }
}

TEST(EstimatorDerivatives, ZeroCutoffIsThePlainBackwardDifference) {
  const Model& model = Icub(4);
  const double T = 0.002;
  Estimator estimator(model, DerivativeOptions(0.0, T));
  EstimatorInput in = estimator.MakeInput();
  EstimatorOutput out = estimator.MakeOutput();
  const JointIndex j = model.JointIndexOf("r_knee");
  const std::vector<double> q = {-0.5, -0.49, -0.47, -0.46};
  for (std::size_t k = 0; k < q.size(); ++k) {
    in.q[j] = q[k];
    ASSERT_EQ(estimator.Estimate(in, &out), Status::kOk);
  }
  EXPECT_NEAR(out.dq[j], (q[3] - q[2]) / T, 1e-9);
  EXPECT_NEAR(out.ddq[j], ((q[3] - q[2]) / T - (q[2] - q[1]) / T) / T, 1e-6);
}

TEST(EstimatorLowpass, FirstOrderStepResponseAndRestartAfterAFault) {
  const Model& model = Icub(4);
  EstimatorOptions options = OptionsWithFrames(kFiveContacts);
  options.ft.assign(model.sensors().size(), FtPreprocessing{});
  const SensorIndex leg = model.SensorIndexOf("r_leg_ft");
  const double fc = 20.0;
  const double T = options.sample_period;
  options.ft[leg].lowpass_cutoff_hz = fc;
  Estimator estimator(model, options);
  EstimatorInput in = estimator.MakeInput();
  EstimatorOutput out = estimator.MakeOutput();
  const double alpha = 1.0 - std::exp(-2.0 * kPi * fc * T);
  // The filtered reading is observable through the linear map readings -> torques: compare a
  // filtered run against unfiltered runs with the expected filtered values.
  Estimator reference(model, OptionsWithFrames(kFiveContacts));
  EstimatorOutput expected = reference.MakeOutput();
  std::mt19937 rng(111);
  const State state = RandomState(model, rng);
  const Truth truth = MakeTruth(model, state, WrenchContacts(model, kFiveContacts), rng);
  FillInput(state, truth.readings, &in);
  EstimatorInput ref_in = in;
  const Vec6 x0 = truth.readings[leg];
  const Vec6 x1 = x0 + Vec6(10, -5, 20, 1, 2, -1);
  for (int k = 0; k < 30; ++k) {
    in.ft[leg] = k == 0 ? x0 : x1;
    ASSERT_EQ(estimator.Estimate(in, &out), Status::kOk);
    ref_in.ft[leg] = x0 + (x1 - x0) * (1.0 - std::pow(1.0 - alpha, k));
    ASSERT_EQ(reference.Estimate(ref_in, &expected), Status::kOk);
    EXPECT_LT(MaxAbs(out.joint_torques - expected.joint_torques), 1e-9) << k;
  }
  // A NaN sample invalidates the sensor; the filter restarts at the next valid reading.
  in.ft[leg][0] = std::numeric_limits<double>::quiet_NaN();
  ASSERT_EQ(estimator.Estimate(in, &out), Status::kOk);
  EXPECT_EQ(out.sensor_health[leg], SensorHealth::kNonFinite);
  in.ft[leg] = x0;
  ASSERT_EQ(estimator.Estimate(in, &out), Status::kOk);
  ref_in.ft[leg] = x0;
  ASSERT_EQ(reference.Estimate(ref_in, &expected), Status::kOk);
  EXPECT_LT(MaxAbs(out.joint_torques - expected.joint_torques), 1e-9);
  EXPECT_LT(MaxAbs(out.joint_torques - truth.tau), 1e-9);
}

}  // namespace
}  // namespace wbe::core::test
