// The estimator's contact sets: validation, grouping by sub-model, rank check, messages.

#include "contact_planning.hpp"

#include <algorithm>
#include <sstream>

namespace wbe::core::detail {

int Unknowns(ContactKind kind) {
  switch (kind) {
    case ContactKind::kWrench:
      return 6;
    case ContactKind::kForce:
      return 3;
    case ContactKind::kForceDirection:
      return 1;
  }
  return 0;
}

bool DirectionUsable(const Contact& c) {
  return c.direction.allFinite() && c.direction.norm() >= 1e-9;
}

void ContactSet::Reserve(int nsub, int nbodies) {
  const auto capacity = static_cast<std::size_t>(kMaxUnknowns * nsub);
  contacts.reserve(capacity);
  members.reserve(capacity);
  first.resize(nsub, 0);
  count.resize(nsub, 0);
  unknowns.resize(nsub, 0);
  path.reserve(nbodies);
  on_path.resize(nbodies, 0);
}

int ContactSolver::FillColumns(const Model& model, const Data& data, const ContactSet& set,
                               SubModelIndex s) {
  const int k = set.unknowns[s];
  A.resize(6, k);
  int col = 0;
  for (int m = 0; m < set.count[s]; ++m) {
    const Contact& c = set.contacts[set.members[set.first[s] + m]];
    const Frame& fr = model.frames()[c.frame];
    const Transform X = data.X_base_body[fr.body] * fr.X_body_frame;
    // A wrench [f; n] at c (c coordinates) is [R f; R n + p x R f] at the base origin.
    const Mat3 PR = Skew(X.p) * X.R;
    switch (c.kind) {
      case ContactKind::kWrench:
        A.block<3, 3>(0, col) = X.R;
        A.block<3, 3>(3, col) = PR;
        A.block<3, 3>(0, col + 3).setZero();
        A.block<3, 3>(3, col + 3) = X.R;
        col += 6;
        break;
      case ContactKind::kForce:
        A.block<3, 3>(0, col) = X.R;
        A.block<3, 3>(3, col) = PR;
        col += 3;
        break;
      case ContactKind::kForceDirection:
        A.block<3, 1>(0, col) = X.R * c.direction;
        A.block<3, 1>(3, col) = PR * c.direction;
        col += 1;
        break;
    }
  }
  return k;
}

int ContactSolver::Factor() {
  qr.setThreshold(kRankTolerance);
  qr.compute(A);
  return static_cast<int>(qr.rank());
}

Status PlanContacts(const Model& model, const Data& ref_data, std::span<const Contact> contacts,
                    ContactSet* set, ContactSolver* solver, PlanDiagnosis* diag) {
  const int nsub = static_cast<int>(model.submodels().size());
  const int nbodies = model.nbodies();
  PlanDiagnosis local;
  PlanDiagnosis& dg = diag ? *diag : local;
  dg = PlanDiagnosis{};
  if (contacts.size() > static_cast<std::size_t>(kMaxUnknowns * nsub)) {
    dg.problem = PlanProblem::kCapacity;
    return Status::kBadSize;
  }
  const auto nframes = static_cast<FrameIndex>(model.frames().size());
  std::fill(set->count.begin(), set->count.end(), 0);
  std::fill(set->unknowns.begin(), set->unknowns.end(), 0);
  for (std::size_t i = 0; i < contacts.size(); ++i) {
    const Contact& c = contacts[i];
    if (c.frame < 0 || c.frame >= nframes) {
      dg.problem = PlanProblem::kBadFrame;
      dg.contact = static_cast<int>(i);
      return Status::kBadIndex;
    }
    const int u = Unknowns(c.kind);
    if (u == 0) {
      dg.problem = PlanProblem::kBadKind;
      dg.contact = static_cast<int>(i);
      return Status::kBadIndex;
    }
    if (c.kind == ContactKind::kForceDirection && !DirectionUsable(c)) {
      dg.problem = PlanProblem::kBadDirection;
      dg.contact = static_cast<int>(i);
      return Status::kIllPosed;
    }
    const SubModelIndex s = model.SubModelOfFrame(c.frame);
    set->count[s] += 1;
    set->unknowns[s] += u;
  }
  for (SubModelIndex s = 0; s < nsub; ++s) {
    if (set->count[s] == 0) {
      dg.problem = PlanProblem::kNoContact;
      dg.submodel = s;
      return Status::kIllPosed;
    }
    if (set->unknowns[s] > kMaxUnknowns) {
      dg.problem = PlanProblem::kTooManyUnknowns;
      dg.submodel = s;
      dg.unknowns = set->unknowns[s];
      return Status::kIllPosed;
    }
  }
  // Group the contacts by sub-model (stable: in the given order within a sub-model).
  int start = 0;
  for (SubModelIndex s = 0; s < nsub; ++s) {
    set->first[s] = start;
    start += set->count[s];
  }
  set->contacts.assign(contacts.begin(), contacts.end());
  set->members.resize(contacts.size());
  std::fill(set->count.begin(), set->count.end(), 0);
  for (std::size_t i = 0; i < contacts.size(); ++i) {
    const SubModelIndex s = model.SubModelOfFrame(contacts[i].frame);
    set->members[set->first[s] + set->count[s]++] = static_cast<int>(i);
  }
  // Rank at the reference configuration (structural rank; a configuration-dependent
  // singularity is caught per sample).
  for (SubModelIndex s = 0; s < nsub; ++s) {
    if (set->SingleWrench(s)) {
      continue;
    }
    const int k = solver->FillColumns(model, ref_data, *set, s);
    const int rank = solver->Factor();
    if (rank < k) {
      dg.problem = PlanProblem::kRankDeficient;
      dg.submodel = s;
      dg.unknowns = k;
      dg.rank = rank;
      return Status::kIllPosed;
    }
  }
  // Bodies between the contacts and the base, in descending (leaf-first) order.
  std::fill(set->on_path.begin(), set->on_path.end(), 0);
  for (const Contact& c : set->contacts) {
    for (BodyIndex b = model.frames()[c.frame].body; b > 0 && !set->on_path[b];
         b = model.bodies()[b].parent) {
      set->on_path[b] = 1;
    }
  }
  set->path.clear();
  for (BodyIndex b = nbodies - 1; b > 0; --b) {
    if (set->on_path[b]) {
      const Body& body = model.bodies()[b];
      const bool moving = body.kind == BodyJointKind::kMoving;
      set->path.push_back({b, body.parent, moving ? body.joint : kNone,
                           moving && model.joints()[body.joint].type == JointType::kPrismatic});
    }
  }
  return Status::kOk;
}

std::string SubModelLabel(const Model& model, SubModelIndex s) {
  const SubModel& sm = model.submodels()[s];
  std::vector<const std::string*> links;
  for (BodyIndex b : sm.bodies) {
    for (const std::string& l : model.bodies()[b].links) {
      links.push_back(&l);
    }
  }
  std::ostringstream os;
  os << "sub-model '" << sm.name << "' (links ";
  const std::size_t shown = std::min<std::size_t>(links.size(), 4);
  for (std::size_t i = 0; i < shown; ++i) {
    os << (i ? ", " : "") << *links[i];
  }
  if (links.size() > shown) {
    os << " and " << links.size() - shown << " more";
  }
  os << ")";
  return os.str();
}

std::string ContactLabel(const Model& model, const Contact& c) {
  std::ostringstream os;
  if (c.frame >= 0 && c.frame < static_cast<FrameIndex>(model.frames().size())) {
    os << model.frames()[c.frame].name;
  } else {
    os << "frame #" << c.frame;
  }
  os << " (" << ToString(c.kind);
  if (c.kind == ContactKind::kForceDirection) {
    os << " [" << c.direction.x() << ", " << c.direction.y() << ", " << c.direction.z() << "]";
  }
  os << ")";
  return os.str();
}

std::string ExplainPlan(const Model& model, std::span<const Contact> contacts,
                        const PlanDiagnosis& d) {
  const int nsub = static_cast<int>(model.submodels().size());
  std::ostringstream os;
  auto list = [&](SubModelIndex s) {
    std::ostringstream l;
    l << "[";
    bool first = true;
    for (const Contact& c : contacts) {
      if (c.frame >= 0 && c.frame < static_cast<FrameIndex>(model.frames().size()) &&
          model.SubModelOfFrame(c.frame) == s) {
        l << (first ? "" : ", ") << ContactLabel(model, c);
        first = false;
      }
    }
    l << "]";
    return l.str();
  };
  switch (d.problem) {
    case PlanProblem::kNone:
      return "";
    case PlanProblem::kCapacity:
      os << contacts.size() << " contacts exceed the capacity of " << kMaxUnknowns * nsub
         << " (6 per sub-model)";
      break;
    case PlanProblem::kBadFrame:
      os << "contact #" << d.contact << " has frame index " << contacts[d.contact].frame
         << ", not a frame of " << model.source() << " (0.." << model.frames().size() - 1
         << ")";
      break;
    case PlanProblem::kBadKind:
      os << "contact #" << d.contact << " has an unknown kind";
      break;
    case PlanProblem::kBadDirection:
      os << "contact " << ContactLabel(model, contacts[d.contact])
         << ": a force_direction contact needs a finite, non-zero direction";
      break;
    case PlanProblem::kTooManyUnknowns:
      os << SubModelLabel(model, d.submodel) << " has contacts " << list(d.submodel) << " with "
         << d.unknowns
         << " unknowns; one sub-model's wrench balance gives 6 equations, so at most 6 "
            "unknowns (wrench = 6, force = 3, force_direction = 1)";
      break;
    case PlanProblem::kNoContact: {
      const SubModel& sm = model.submodels()[d.submodel];
      os << SubModelLabel(model, d.submodel) << " has no contact; every sub-model needs one "
         << "(its frames include ";
      const std::size_t shown = std::min<std::size_t>(sm.frames.size(), 4);
      for (std::size_t i = 0; i < shown; ++i) {
        os << (i ? ", " : "") << model.frames()[sm.frames[i]].name;
      }
      os << ")";
      break;
    }
    case PlanProblem::kRankDeficient:
      os << SubModelLabel(model, d.submodel) << " has contacts " << list(d.submodel) << " with "
         << d.unknowns << " unknowns but rank " << d.rank
         << ": they do not determine the wrenches (e.g. two pure forces leave the force along "
            "the line joining them unknown; two at one point, or a wrench with anything else, "
            "add nothing); choose contacts with independent effects";
      break;
  }
  return os.str();
}

}  // namespace wbe::core::detail
