#pragma once
/// Signal analysis for `wbe experiment` (offline, after a run; may allocate): a radix-2 FFT,
/// Welch cross-spectral transfer-function estimates and a straight-line fit with a confidence
/// interval. See docs/experiments.md.

#include <complex>
#include <vector>

namespace wbe::service {

/// In-place iterative radix-2 FFT (X[k] = sum_n x[n] e^{-2 pi i k n / N}); N a power of two.
/// Throws std::invalid_argument otherwise.
void Fft(std::vector<std::complex<double>>& x);

/// H(f) = S_uy(f) / S_uu(f) by Welch's method: segments of `segment` samples (a power of two),
/// Hann window, 50 % overlap (plus one segment ending at the last sample if the hop leaves a
/// tail), each segment's mean removed. Bins from 0 to Nyquist.
struct TransferEstimate {
  std::vector<double> frequency_hz;
  std::vector<std::complex<double>> H;
  std::vector<double> coherence;  ///< |S_uy|^2 / (S_uu S_yy), in [0, 1]
  int segments = 0;
};
TransferEstimate EstimateTransfer(const std::vector<double>& u, const std::vector<double>& y,
                                  double sample_period, int segment);

/// y = slope x + intercept by least squares; the slope's two-sided 95 % confidence interval
/// from Student's t with n - 2 degrees of freedom.
struct LineFit {
  double slope = 0.0;
  double intercept = 0.0;
  double slope_stderr = 0.0;
  double ci_low = 0.0, ci_high = 0.0;
  int n = 0;
};
/// Throws std::invalid_argument for fewer than 3 points or x without spread.
LineFit FitLine(const std::vector<double>& x, const std::vector<double>& y);

/// The 0.975 quantile of Student's t with `dof` >= 1 degrees of freedom.
double StudentT975(int dof);

}  // namespace wbe::service
