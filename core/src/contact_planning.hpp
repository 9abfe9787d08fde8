#pragma once
// Internal (never installed): the estimator's contact sets. Validating a set (per sub-model at
// least one contact, at most 6 unknowns, full column rank at a reference configuration),
// grouping it by sub-model, and the setup messages that explain a refusal. See
// docs/estimator.md, "Contacts".

#include <span>
#include <string>
#include <vector>

#include <Eigen/QR>

#include "wbe/core/dynamics.hpp"
#include "wbe/core/estimator.hpp"

namespace wbe::core::detail {

/// One sub-model's wrench balance has 6 equations, so at most 6 unknowns per sub-model.
constexpr int kMaxUnknowns = 6;
/// A pivot of the contact matrix's QR below this fraction of the largest counts as zero.
constexpr double kRankTolerance = 1e-7;

/// 6 x k, k <= 6: a sub-model's contact columns, fixed capacity (no allocation).
using Mat6K = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, kMaxUnknowns>;
/// k <= 6 unknowns.
using VecK = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxUnknowns, 1>;
using ContactQr = Eigen::ColPivHouseholderQR<Mat6K>;

/// Unknowns of one contact: 6 (wrench), 3 (force), 1 (force of known direction), 0 (no kind).
int Unknowns(ContactKind kind);

/// True when a kForceDirection contact's direction is usable (finite, not zero).
bool DirectionUsable(const Contact& c);

/// Cycle: contact c's wrench in its own frame, about its origin ([f; n], N and N m), from the
/// solved unknowns x[at .. at + Unknowns(c.kind)).
template <typename Vec>
Vec6 ContactWrench(const Contact& c, const Vec& x, int at) {
  Vec6 F = Vec6::Zero();
  switch (c.kind) {
    case ContactKind::kWrench:
      F = x.template segment<6>(at);
      break;
    case ContactKind::kForce:
      F.head<3>() = x.template segment<3>(at);
      break;
    case ContactKind::kForceDirection:
      F.head<3>() = x[at] * c.direction;
      break;
  }
  return F;
}

/// One validated contact set: the contacts and, per sub-model, which of them act on it.
/// Every buffer has its capacity fixed at setup (Reserve), so re-planning never allocates.
struct ContactSet {
  std::vector<Contact> contacts;  ///< capacity: 6 per sub-model
  std::vector<int> first;         ///< per sub-model: start in `members`
  std::vector<int> count;         ///< per sub-model: number of contacts
  std::vector<int> unknowns;      ///< per sub-model
  std::vector<int> members;       ///< contact indices grouped by sub-model
  /// A body between the contacts and the base (compact, for the per-sample loop).
  struct PathBody {
    BodyIndex body = kNone;
    BodyIndex parent = kNone;
    JointIndex joint = kNone;  ///< kNone for a sensor cut
    bool prismatic = false;
  };
  std::vector<PathBody> path;  ///< descending (leaf first)
  std::vector<char> on_path;   ///< scratch, per body

  /// Setup. std::vector copies keep sizes, not capacities: call again on every copy.
  void Reserve(int nsub, int nbodies);
  /// True when sub-model s has one full-wrench contact (solved exactly, no QR).
  [[nodiscard]] bool SingleWrench(SubModelIndex s) const {
    return count[s] == 1 && contacts[members[first[s]]].kind == ContactKind::kWrench;
  }
};

/// Scratch of the rank-checked least squares (eq. 7-8), fixed capacity.
struct ContactSolver {
  ContactQr qr{6, kMaxUnknowns};
  Mat6K A{6, kMaxUnknowns};
  /// Cycle: resizes A to 6 x k and fills it with sub-model s's contact columns at the
  /// kinematics in `data`; returns k. The columns map the contacts' unknowns (frame
  /// coordinates: [f; n], f, or the magnitude along the direction) to the wrench they exert at
  /// the base origin, in base coordinates: [R; p x R] for a force, [0; R] for a moment, with
  /// R = R_0c, p = p_0c.
  int FillColumns(const Model& model, const Data& data, const ContactSet& set, SubModelIndex s);
  /// Cycle: factors A (column-pivoting Householder QR, kRankTolerance); returns its rank.
  int Factor();
};

/// Why a contact set is refused, for messages.
enum class PlanProblem {
  kNone,
  kCapacity,
  kBadFrame,
  kBadKind,
  kBadDirection,
  kTooManyUnknowns,
  kNoContact,
  kRankDeficient,
};

struct PlanDiagnosis {
  PlanProblem problem = PlanProblem::kNone;
  SubModelIndex submodel = kNone;
  int contact = kNone;  ///< offending contact index (frame, kind, direction problems)
  int unknowns = 0;
  int rank = 0;
};

/// Cycle: validates `contacts` (structural rank at the kinematics in `ref_data`, the reference
/// configuration) and fills `set`; kBadSize (capacity), kBadIndex (frame, kind) or kIllPosed
/// otherwise, with the reason in `diag` when given. `set` is meaningless after a refusal.
Status PlanContacts(const Model& model, const Data& ref_data, std::span<const Contact> contacts,
                    ContactSet* set, ContactSolver* solver, PlanDiagnosis* diag);

/// Setup: "sub-model 'name' (links a, b, c, d and N more)".
std::string SubModelLabel(const Model& model, SubModelIndex s);
/// Setup: "frame (kind)" or "frame (force_direction [x, y, z])".
std::string ContactLabel(const Model& model, const Contact& c);
/// Setup: why PlanContacts refused `contacts`, naming the sub-model, its links and contacts.
std::string ExplainPlan(const Model& model, std::span<const Contact> contacts,
                        const PlanDiagnosis& d);

}  // namespace wbe::core::detail
