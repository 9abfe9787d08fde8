// Offset calibration (setup-time): offsets = mean(measured - predicted) over samples taken in
// a known contact condition, the prediction from the model alone (docs/estimator.md, "Offset
// calibration").

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/QR>

#include "estimator_impl.hpp"

namespace wbe::core {

using detail::ContactLabel;
using detail::ContactWrench;
using detail::DirectionUsable;
using detail::Finite;
using detail::FtSizesOk;
using detail::kRankTolerance;
using detail::PreprocessFt;
using detail::Unknowns;

namespace {

/// Setup: the whole-body balance of a calibration condition, decomposed: the matrix maps the
/// contacts' unknowns (`unknowns` in all) to a wrench at the base origin, base coordinates,
/// at the kinematics held by `data`.
Eigen::CompleteOrthogonalDecomposition<MatX> WholeBodyBalance(const Model& model,
                                                              const Data& data,
                                                              std::span<const Contact> condition,
                                                              int unknowns) {
  MatX A = MatX::Zero(6, unknowns);
  int col = 0;
  for (const Contact& c : condition) {
    // The columns of ContactSolver::FillColumns, built through the 6x6 force matrix. Not
    // shared: the force_direction column (one 6x3 times 3 product here, two 3x3 products
    // there) rounds differently, and sharing would move calibrated offsets by an ulp.
    const Mat6 X = FramePose(model, data, c.frame).ForceMatrix();
    const int u = Unknowns(c.kind);
    if (c.kind == ContactKind::kForceDirection) {
      A.col(col) = X.leftCols<3>() * c.direction;
    } else {
      A.middleCols(col, u) = X.leftCols(u);
    }
    col += u;
  }
  Eigen::CompleteOrthogonalDecomposition<MatX> cod;
  cod.setThreshold(kRankTolerance);
  cod.compute(A);
  return cod;
}

}  // namespace

void Estimator::BeginOffsetCalibration(std::span<const Contact> condition) {
  Impl& m = *impl_;
  std::vector<Contact> cond(condition.begin(), condition.end());
  if (cond.empty()) {
    cond.push_back(Contact{0, ContactKind::kWrench, Vec3::UnitZ()});
  }
  const auto nframes = static_cast<FrameIndex>(model_->frames().size());
  int unknowns = 0;
  for (const Contact& c : cond) {
    if (c.frame < 0 || c.frame >= nframes) {
      throw EstimatorError("offset calibration: contact frame index " + std::to_string(c.frame) +
                           " is not a frame of " + model_->source());
    }
    if (c.kind == ContactKind::kForceDirection && !DirectionUsable(c)) {
      throw EstimatorError("offset calibration: contact " + ContactLabel(*model_, c) +
                           " needs a finite, non-zero direction");
    }
    unknowns += Unknowns(c.kind);
  }
  // Whole-body rank at the reference configuration.
  const Eigen::CompleteOrthogonalDecomposition<MatX> cod =
      WholeBodyBalance(*model_, m.ref_data, cond, unknowns);
  const auto rank = static_cast<int>(cod.rank());
  if (rank < std::min(unknowns, 6)) {
    std::string labels;
    for (const Contact& c : cond) {
      labels += (labels.empty() ? "" : ", ") + ContactLabel(*model_, c);
    }
    throw EstimatorError("offset calibration: the condition [" + labels + "] has " +
                         std::to_string(unknowns) + " unknowns but rank " + std::to_string(rank) +
                         "; the whole-body balance cannot determine its wrenches");
  }
  m.calibrating = true;
  m.calib_condition = std::move(cond);
  m.calib_sum.assign(m.nsensors, Vec6::Zero());
  m.calib_count.assign(m.nsensors, 0);
  m.calib_last_health.assign(m.nsensors, SensorHealth::kOk);
}

Status Estimator::AddCalibrationSample(const EstimatorInput& in) {
  Impl& m = *impl_;
  if (!m.calibrating) {
    return Status::kNotComputed;
  }
  const Model& model = *model_;
  const int nq = m.nq;
  if (in.q.size() != nq || in.dq.size() != nq || in.ddq.size() != nq ||
      !FtSizesOk(in, m.nsensors)) {
    return Status::kBadSize;
  }
  if (!std::isfinite(in.t) || !Finite(in.q) || !Finite(in.dq) || !Finite(in.ddq) ||
      !Finite(in.imu)) {
    return Status::kNonFinite;
  }
  const BaseMotion base = m.BaseFromImu(in.q, in.dq, in.ddq, in.imu);
  VecX tau(nq);
  Data& d = m.data;
  if (const Status s = Rnea(model, &d, in.q, in.dq, in.ddq, base, {}, tau); s != Status::kOk) {
    return s;
  }
  // The condition's wrenches from the whole-body balance: sum_c X_0c^* F_c = base wrench.
  int unknowns = 0;
  for (const Contact& c : m.calib_condition) {
    unknowns += Unknowns(c.kind);
  }
  const Eigen::CompleteOrthogonalDecomposition<MatX> cod =
      WholeBodyBalance(model, d, m.calib_condition, unknowns);
  if (cod.rank() < std::min(unknowns, 6)) {
    return Status::kIllPosed;
  }
  const VecX x = cod.solve(VecX(d.base_wrench));
  std::vector<ExternalWrench> external;
  int col = 0;
  for (const Contact& c : m.calib_condition) {
    external.push_back({c.frame, ContactWrench(c, x, col)});
    col += Unknowns(c.kind);
  }
  if (const Status s = Rnea(model, &d, in.q, in.dq, in.ddq, base, external, tau);
      s != Status::kOk) {
    return s;
  }
  for (int i = 0; i < m.nsensors; ++i) {
    Vec6 measured;
    const SensorHealth h = PreprocessFt(options_, in, i, /*with_offset=*/false, &measured);
    m.calib_last_health[i] = h;
    if (h != SensorHealth::kOk) {
      continue;
    }
    Vec6 predicted;
    (void)SensorWrench(model, d, i, &predicted);
    m.calib_sum[i] += measured - predicted;
    m.calib_count[i] += 1;
  }
  return Status::kOk;
}

std::vector<Vec6> Estimator::FinishOffsetCalibration() {
  Impl& m = *impl_;
  if (!m.calibrating) {
    throw EstimatorError("offset calibration: FinishOffsetCalibration without "
                         "BeginOffsetCalibration");
  }
  std::string missing;
  for (int i = 0; i < m.nsensors; ++i) {
    if (m.calib_count[i] == 0) {
      missing += (missing.empty() ? "" : ", ") + model_->sensors()[i].name + " (last: " +
                 std::string(ToString(m.calib_last_health[i])) + ")";
    }
  }
  if (!missing.empty()) {
    throw EstimatorError("offset calibration: no valid sample for sensor(s) " + missing);
  }
  std::vector<Vec6> offsets(m.nsensors);
  for (int i = 0; i < m.nsensors; ++i) {
    offsets[i] = m.calib_sum[i] / m.calib_count[i];
  }
  m.calibrating = false;
  SetOffsets(offsets);
  return offsets;
}

std::vector<Vec6> Estimator::offsets() const {
  std::vector<Vec6> out(impl_->nsensors, Vec6::Zero());
  for (std::size_t i = 0; i < options_.ft.size(); ++i) {
    out[i] = options_.ft[i].offset;
  }
  return out;
}

void Estimator::SetOffsets(std::span<const Vec6> offsets) {
  const int ns = impl_->nsensors;
  if (static_cast<int>(offsets.size()) != ns) {
    throw EstimatorError("estimator offsets: got " + std::to_string(offsets.size()) +
                         " offsets, expected one per selected sensor (" + std::to_string(ns) +
                         ")");
  }
  for (int i = 0; i < ns; ++i) {
    if (!offsets[i].allFinite()) {
      throw EstimatorError("estimator offsets: sensor '" + model_->sensors()[i].name +
                           "' has a non-finite offset");
    }
  }
  if (options_.ft.empty()) {
    options_.ft.assign(ns, FtPreprocessing{});
  }
  for (int i = 0; i < ns; ++i) {
    options_.ft[i].offset = offsets[i];
  }
}

}  // namespace wbe::core
