#include "service/experiment_analysis.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace wbe::service {

void Fft(std::vector<std::complex<double>>& x) {
  const std::size_t n = x.size();
  if (n == 0 || (n & (n - 1)) != 0) {
    throw std::invalid_argument("FFT: length " + std::to_string(n) + " is not a power of two");
  }
  // Bit-reversal permutation.
  for (std::size_t i = 1, j = 0; i < n; ++i) {
    std::size_t bit = n >> 1;
    for (; (j & bit) != 0; bit >>= 1) {
      j ^= bit;
    }
    j ^= bit;
    if (i < j) {
      std::swap(x[i], x[j]);
    }
  }
  // Butterflies.
  for (std::size_t len = 2; len <= n; len <<= 1) {
    const double angle = -2.0 * std::numbers::pi / static_cast<double>(len);
    const std::complex<double> w_len(std::cos(angle), std::sin(angle));
    for (std::size_t i = 0; i < n; i += len) {
      std::complex<double> w(1.0, 0.0);
      for (std::size_t k = 0; k < len / 2; ++k) {
        const std::complex<double> a = x[i + k];
        const std::complex<double> b = x[i + k + len / 2] * w;
        x[i + k] = a + b;
        x[i + k + len / 2] = a - b;
        w *= w_len;
      }
    }
  }
}

TransferEstimate EstimateTransfer(const std::vector<double>& u, const std::vector<double>& y,
                                  double sample_period, int segment) {
  if (u.size() != y.size()) {
    throw std::invalid_argument("transfer estimate: input has " + std::to_string(u.size()) +
                                " samples, output " + std::to_string(y.size()));
  }
  const auto L = static_cast<std::size_t>(segment);
  if (segment < 8 || u.size() < L) {
    throw std::invalid_argument("transfer estimate: " + std::to_string(u.size()) +
                                " samples is shorter than one segment of " +
                                std::to_string(segment));
  }
  std::vector<double> window(L);
  for (std::size_t n = 0; n < L; ++n) {
    window[n] = 0.5 - 0.5 * std::cos(2.0 * std::numbers::pi * static_cast<double>(n) /
                                     static_cast<double>(L));
  }
  const std::size_t bins = L / 2 + 1;
  std::vector<std::complex<double>> Suy(bins), U(L), Y(L);
  std::vector<double> Suu(bins, 0.0), Syy(bins, 0.0);
  TransferEstimate out;
  // Segment starts: every L/2, plus one ending at the last sample when the hop leaves a tail
  // uncovered (a chirp's highest frequencies live there).
  std::vector<std::size_t> starts;
  for (std::size_t start = 0; start + L <= u.size(); start += L / 2) {
    starts.push_back(start);
  }
  if (starts.back() + L < u.size()) {
    starts.push_back(u.size() - L);
  }
  for (const std::size_t start : starts) {
    double mu = 0.0, my = 0.0;
    for (std::size_t n = 0; n < L; ++n) {
      mu += u[start + n];
      my += y[start + n];
    }
    mu /= static_cast<double>(L);
    my /= static_cast<double>(L);
    for (std::size_t n = 0; n < L; ++n) {
      U[n] = window[n] * (u[start + n] - mu);
      Y[n] = window[n] * (y[start + n] - my);
    }
    Fft(U);
    Fft(Y);
    for (std::size_t k = 0; k < bins; ++k) {
      Suy[k] += std::conj(U[k]) * Y[k];
      Suu[k] += std::norm(U[k]);
      Syy[k] += std::norm(Y[k]);
    }
    ++out.segments;
  }
  for (std::size_t k = 0; k < bins; ++k) {
    out.frequency_hz.push_back(static_cast<double>(k) / (static_cast<double>(L) * sample_period));
    out.H.push_back(Suu[k] > 0.0 ? Suy[k] / Suu[k] : std::complex<double>(0.0, 0.0));
    const double denominator = Suu[k] * Syy[k];
    out.coherence.push_back(denominator > 0.0 ? std::norm(Suy[k]) / denominator : 0.0);
  }
  return out;
}

double StudentT975(int dof) {
  // Two-sided 95 % points of Student's t (standard tables), dof 1..30.
  static constexpr double kTable[] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306,
                                      2.262,  2.228, 2.201, 2.179, 2.160, 2.145, 2.131, 2.120,
                                      2.110,  2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064,
                                      2.060,  2.056, 2.052, 2.048, 2.045, 2.042};
  if (dof < 1) {
    throw std::invalid_argument("Student t: dof must be >= 1, got " + std::to_string(dof));
  }
  if (dof <= 30) {
    return kTable[dof - 1];
  }
  // Cornish-Fisher expansion about the normal quantile 1.95996 (error < 1e-4 for dof > 30).
  const double z = 1.959964;
  const double d = static_cast<double>(dof);
  return z + (z * z * z + z) / (4.0 * d) +
         (5.0 * std::pow(z, 5) + 16.0 * z * z * z + 3.0 * z) / (96.0 * d * d);
}

LineFit FitLine(const std::vector<double>& x, const std::vector<double>& y) {
  if (x.size() != y.size() || x.size() < 3) {
    throw std::invalid_argument("line fit: needs >= 3 (x, y) pairs, got " +
                                std::to_string(x.size()) + " x and " + std::to_string(y.size()) +
                                " y");
  }
  const auto n = static_cast<double>(x.size());
  double mx = 0.0, my = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    mx += x[i];
    my += y[i];
  }
  mx /= n;
  my /= n;
  double sxx = 0.0, sxy = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    sxy += (x[i] - mx) * (y[i] - my);
  }
  if (!(sxx > 0.0)) {
    throw std::invalid_argument("line fit: x has no spread");
  }
  LineFit fit;
  fit.n = static_cast<int>(x.size());
  fit.slope = sxy / sxx;
  fit.intercept = my - fit.slope * mx;
  double sse = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double r = y[i] - fit.intercept - fit.slope * x[i];
    sse += r * r;
  }
  fit.slope_stderr = std::sqrt(sse / (n - 2.0) / sxx);
  const double t = StudentT975(fit.n - 2);
  fit.ci_low = fit.slope - t * fit.slope_stderr;
  fit.ci_high = fit.slope + t * fit.slope_stderr;
  return fit;
}

}  // namespace wbe::service
