// The experiments' analysis (service/experiment_analysis.hpp): FFT against the DFT sum, Welch's
// transfer estimate of a known discrete system, and the line fit's interval against its
// definition.

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <random>
#include <vector>

#include "service/experiment_analysis.hpp"

namespace wbe::service {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(Fft, MatchesTheDftSum) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n01;
  for (int size : {1, 2, 8, 64, 256}) {
    std::vector<std::complex<double>> x(size);
    for (auto& v : x) {
      v = {n01(rng), n01(rng)};
    }
    std::vector<std::complex<double>> X = x;
    Fft(X);
    for (int k = 0; k < size; ++k) {
      std::complex<double> sum = 0.0;
      for (int m = 0; m < size; ++m) {
        sum += x[m] * std::polar(1.0, -2.0 * kPi * k * m / size);
      }
      EXPECT_LT(std::abs(X[k] - sum), 1e-10 * size) << size << " bin " << k;
    }
  }
  std::vector<std::complex<double>> bad(6);
  EXPECT_THROW(Fft(bad), std::invalid_argument);
}

// y = a known IIR filter of white noise u: the estimate approaches the filter's response where
// the noise excites it (coherence ~1); the bias of a Hann-windowed Welch estimate of a smooth
// response is second order in the response's curvature over a bin, small here.
TEST(Welch, RecoversAKnownTransferFunction) {
  const double T = 0.001;
  const double a = std::exp(-2.0 * kPi * 20.0 * T);  // a 20 Hz one-pole, unit DC gain
  std::mt19937 rng(5);
  std::normal_distribution<double> n01;
  std::vector<double> u(65536), y(u.size());
  double state = 0.0;
  for (std::size_t n = 0; n < u.size(); ++n) {
    u[n] = n01(rng);
    y[n] = state = a * state + (1.0 - a) * u[n];
  }
  const TransferEstimate P = EstimateTransfer(u, y, T, 1024);
  EXPECT_EQ(P.segments, 127);
  for (std::size_t k = 1; k < P.H.size(); k += 7) {
    const double f = P.frequency_hz[k];
    const std::complex<double> z_inv = std::polar(1.0, -2.0 * kPi * f * T);
    const std::complex<double> H = (1.0 - a) / (1.0 - a * z_inv);
    EXPECT_LT(std::abs(P.H[k] - H), 0.02 * std::abs(H) + 1e-3) << f << " Hz";
    EXPECT_GT(P.coherence[k], 0.99) << f << " Hz";
  }
  EXPECT_THROW(EstimateTransfer(u, std::vector<double>(10), T, 1024), std::invalid_argument);
  EXPECT_THROW(EstimateTransfer(std::vector<double>(100), std::vector<double>(100), T, 1024),
               std::invalid_argument);
}

TEST(LineFit, ExactLineAndIntervalDefinition) {
  const std::vector<double> x = {-0.3, -0.1, 0.0, 0.2, 0.4};
  std::vector<double> y;
  for (double v : x) {
    y.push_back(0.6 * v + 0.01);
  }
  LineFit fit = FitLine(x, y);
  EXPECT_NEAR(fit.slope, 0.6, 1e-14);
  EXPECT_NEAR(fit.intercept, 0.01, 1e-14);
  EXPECT_NEAR(fit.ci_high - fit.ci_low, 0.0, 1e-12);
  // With residuals: CI = slope +- t(n-2) sqrt(SSE / (n-2) / Sxx).
  y[1] += 0.02;
  y[3] -= 0.01;
  fit = FitLine(x, y);
  double mx = 0.0;
  for (double v : x) {
    mx += v / 5.0;
  }
  double sxx = 0.0, sse = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
  }
  for (std::size_t i = 0; i < x.size(); ++i) {
    sse += std::pow(y[i] - fit.intercept - fit.slope * x[i], 2);
  }
  const double half = 3.182 * std::sqrt(sse / 3.0 / sxx);
  EXPECT_NEAR(fit.ci_high - fit.slope, half, 1e-12);
  EXPECT_NEAR(fit.slope - fit.ci_low, half, 1e-12);
  EXPECT_THROW(FitLine({1.0, 1.0, 1.0}, {0.0, 1.0, 2.0}), std::invalid_argument);
  EXPECT_THROW(FitLine({1.0, 2.0}, {0.0, 1.0}), std::invalid_argument);
}

// The t quantiles: the table's ends and the large-dof expansion meet the normal 1.96.
TEST(LineFit, StudentQuantiles) {
  EXPECT_DOUBLE_EQ(StudentT975(1), 12.706);
  EXPECT_DOUBLE_EQ(StudentT975(30), 2.042);
  EXPECT_NEAR(StudentT975(31), 2.040, 1e-3);
  EXPECT_NEAR(StudentT975(120), 1.980, 1e-3);
  EXPECT_NEAR(StudentT975(100000), 1.960, 1e-3);
  EXPECT_THROW(StudentT975(0), std::invalid_argument);
}

}  // namespace
}  // namespace wbe::service
