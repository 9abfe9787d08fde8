// The contact locator (docs/localisation.md): setup of the per-sub-model plan, and the cycle:
// line of action from the residual, consistency test, first entry per link, the rule.

#include "wbe/core/locator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace wbe::core {

void ThresholdsFromNoise(double force_stddev, double moment_stddev, double lever,
                         LocalisationOptions* options) {
  options->min_force = std::max(0.5, 10.0 * force_stddev);
  options->consistency_tolerance = 0.01 + 5.0 * (moment_stddev + lever * force_stddev);
}

ContactLocator::ContactLocator(const Model& model, const LocalisationOptions& options)
    : model_(&model), options_(options) {
  const auto& subs = model.submodels();
  slot_of_.assign(subs.size(), -1);
  if (!options.surfaces) {
    throw LocatorError("estimator.localisation: no collision surfaces were loaded");
  }
  std::string names;
  for (const SubModel& sm : subs) {
    names += (names.empty() ? "" : ", ") + sm.name;
  }
  for (const std::string& name : options.sub_models) {
    const auto it = std::find_if(subs.begin(), subs.end(),
                                 [&](const SubModel& sm) { return sm.name == name; });
    if (it == subs.end()) {
      throw LocatorError("estimator.localisation: unknown sub-model '" + name +
                         "'; the sub-models of " + model.source() + " are: " + names);
    }
    const auto s = static_cast<SubModelIndex>(it - subs.begin());
    if (std::find(sub_models_.begin(), sub_models_.end(), s) != sub_models_.end()) {
      throw LocatorError("estimator.localisation: sub-model '" + name + "' is listed twice");
    }
    sub_models_.push_back(s);
  }
  std::sort(sub_models_.begin(), sub_models_.end());
  const LinkSurfaces& surfaces = *options.surfaces;
  for (SubModelIndex s : sub_models_) {
    Slot slot;
    slot.sub_model = s;
    for (BodyIndex b : subs[static_cast<std::size_t>(s)].bodies) {
      std::vector<int> on_body;
      for (std::size_t i = 0; i < surfaces.links.size(); ++i) {
        if (surfaces.links[i].body == b && surfaces.links[i].triangles() > 0) {
          on_body.push_back(static_cast<int>(i));
        }
      }
      if (!on_body.empty()) {
        slot.bodies.push_back(b);
        slot.surfaces.push_back(std::move(on_body));
      }
    }
    if (slot.bodies.empty()) {
      throw LocatorError("estimator.localisation: sub-model '" +
                         subs[static_cast<std::size_t>(s)].name +
                         "' has no link with collision geometry");
    }
    slot_of_[static_cast<std::size_t>(s)] = static_cast<int>(slots_.size());
    slots_.push_back(std::move(slot));
  }
}

int ContactLocator::SlotOf(SubModelIndex s) const {
  return s >= 0 && static_cast<std::size_t>(s) < slot_of_.size()
             ? slot_of_[static_cast<std::size_t>(s)]
             : -1;
}

void ContactLocator::Reset() {
  for (Slot& slot : slots_) {
    slot.has_last = false;
    slot.averaged = 0;
  }
}

namespace {

/// Slab test of the infinite line p0 + t d against a box; the t interval when it hits.
[[gnu::always_inline]] inline bool LineBox(const Vec3& p0, const Vec3& inv_d, const Vec3& lo,
                                           const Vec3& hi, double* t_near, double* t_far) {
  double t0 = -std::numeric_limits<double>::infinity();
  double t1 = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    double a = (lo[k] - p0[k]) * inv_d[k];
    double b = (hi[k] - p0[k]) * inv_d[k];
    if (std::isnan(a) || std::isnan(b)) {  // d[k] == 0 and p0 on a slab plane
      a = -std::numeric_limits<double>::infinity();
      b = std::numeric_limits<double>::infinity();
    }
    if (a > b) {
      std::swap(a, b);
    }
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
  }
  *t_near = t0;
  *t_far = t1;
  return t0 <= t1;
}

}  // namespace

namespace {

/// Barycentric slack of the ray-triangle test (relative to the triangle: 1e-9 of its size).
constexpr double kOnEdge = 1e-9;

/// Walks the tree of `surface` along the line p0 + t d (body frame) and calls
/// visit(triangle, t, d . n) for every triangle the line crosses (either side) whose box the
/// line meets at some t' in [t_lo, bound()]; `bound` may shrink as the walk goes (the first
/// entry). kEntriesOnly: only triangles the line enters (d . n < 0), skipped before the
/// intersection.
template <bool kEntriesOnly, class Bound, class Visit>
void ForEachCrossing(const LinkSurface& surface, const Vec3& p0, const Vec3& d, double t_lo,
                     Bound bound, Visit visit) {
  if (surface.nodes.empty()) {
    return;
  }
  const Vec3 inv_d = d.cwiseInverse();
  std::array<int, 64> stack{};
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const LinkSurface::Node& node = surface.nodes[static_cast<std::size_t>(stack[--top])];
    double t_near = 0.0;
    double t_far = 0.0;
    if (!LineBox(p0, inv_d, node.min, node.max, &t_near, &t_far) || t_near > bound() ||
        t_far < t_lo) {
      continue;
    }
    if (node.count == 0) {
      if (top + 2 > static_cast<int>(stack.size())) {
        continue;  // deeper than any tree built from 2^60 triangles
      }
      stack[top++] = node.first + 1;
      stack[top++] = node.first;
      continue;
    }
    for (int i = node.first; i < node.first + node.count; ++i) {
      const int tri = surface.order[static_cast<std::size_t>(i)];
      const double dn = surface.normals[static_cast<std::size_t>(tri)].dot(d);
      if (kEntriesOnly && !(dn < 0.0)) {
        continue;  // an exit (or degenerate): the force would pull
      }
      // Moller-Trumbore on the infinite line.
      const Vec3& a = surface.vertices[static_cast<std::size_t>(3 * tri)];
      const Vec3 e1 = surface.vertices[static_cast<std::size_t>(3 * tri + 1)] - a;
      const Vec3 e2 = surface.vertices[static_cast<std::size_t>(3 * tri + 2)] - a;
      const Vec3 pv = d.cross(e2);
      const double det = e1.dot(pv);
      if (std::abs(det) < 1e-18) {
        continue;
      }
      const double inv = 1.0 / det;
      const Vec3 tv = p0 - a;
      // The bounds are widened by kOnEdge, so that a line through an edge or a vertex hits
      // (both triangles: Locate keeps one entry per point).
      const double u = tv.dot(pv) * inv;
      if (u < -kOnEdge || u > 1.0 + kOnEdge) {
        continue;
      }
      const Vec3 qv = tv.cross(e1);
      const double v = d.dot(qv) * inv;
      if (v < -kOnEdge || u + v > 1.0 + kOnEdge) {
        continue;
      }
      visit(tri, e2.dot(qv) * inv, dn, u, v);
    }
  }
}

}  // namespace

namespace {

/// [m] How near an edge the line may cross a triangle for the triangle across that edge to
/// count in the friction-cone test (docs/localisation.md, "Edges").
constexpr double kEdgeBand = 0.002;
/// [m] Entries of one surface closer than this along the line are one point.
constexpr double kSamePoint = 1e-9;

/// The best -d . n over the triangles across the edges of `tri` within kEdgeBand of its point
/// with barycentric coordinates (1 - u - v, u, v); -1 when there is none at or above min_cos.
double EdgeNeighbourCos(const LinkSurface& s, int tri, const Vec3& d, double u, double v,
                        double min_cos) {
  if (s.neighbours.size() != 3 * s.normals.size()) {
    return -1.0;
  }
  const Vec3* p = &s.vertices[static_cast<std::size_t>(3 * tri)];
  const double area2 = (p[1] - p[0]).cross(p[2] - p[0]).norm();
  // Edge k joins vertices k and k + 1; the weight of the vertex opposite it times that
  // vertex's height over the edge is the distance to it.
  const std::array<double, 3> opposite = {v, 1.0 - u - v, u};
  double best = -1.0;
  for (int k = 0; k < 3; ++k) {
    const int other = s.neighbours[static_cast<std::size_t>(3 * tri + k)];
    const double edge = (p[(k + 1) % 3] - p[k]).norm();
    if (other < 0 || !(edge > 0.0) || opposite[static_cast<std::size_t>(k)] * area2 / edge > kEdgeBand) {
      continue;
    }
    const double c = -s.normals[static_cast<std::size_t>(other)].dot(d);
    if (c >= min_cos) {
      best = std::max(best, c);
    }
  }
  return best;
}

}  // namespace

bool FirstEntry(const LinkSurface& surface, const Vec3& p0, const Vec3& d, double* t_entry,
                double* cos_entry) {
  double best = std::numeric_limits<double>::infinity();
  double best_cos = 0.0;
  ForEachCrossing<true>(
      surface, p0, d, -std::numeric_limits<double>::infinity(), [&] { return best; },
      [&](int /*tri*/, double t, double dn, double /*u*/, double /*v*/) {
        if (t < best) {
          best = t;
          best_cos = -dn;
        }
      });
  if (best == std::numeric_limits<double>::infinity()) {
    return false;
  }
  *t_entry = best;
  if (cos_entry != nullptr) {
    *cos_entry = best_cos;
  }
  return true;
}

bool CrossesWithin(const LinkSurface& surface, const Vec3& p0, const Vec3& d, double t_min,
                   double t_max) {
  bool hit = false;
  ForEachCrossing<false>(
      surface, p0, d, t_min,
      [&] { return hit ? -std::numeric_limits<double>::infinity() : t_max; },
      [&](int /*tri*/, double t, double /*dn*/, double /*u*/, double /*v*/) {
        hit = hit || (t >= t_min && t <= t_max);
      });
  return hit;
}

void ContactLocator::Locate(int slot_index, const Data& data, const Vec6& residual_base,
                            double t, LocatedContact* out) {
  Slot& slot = slots_[static_cast<std::size_t>(slot_index)];
  out->sub_model = slot.sub_model;
  out->candidate_count = 0;
  out->entry_count = 0;
  out->hidden_count = 0;
  out->averaged = 0;
  out->link = kNone;
  out->body = kNone;
  const Vec3 f_sample = residual_base.head<3>();
  const double fn_sample = f_sample.norm();
  out->force_base = f_sample;
  if (!(fn_sample >= options_.min_force)) {
    out->status = LocationStatus::kNoForce;
    out->moment_error = fn_sample > 0.0
                            ? std::abs(residual_base.tail<3>().dot(f_sample)) / fn_sample
                            : 0.0;
    slot.has_last = false;  // released: the next contact is a new one
    slot.averaged = 0;
    return;
  }
  // The wrench whose line is cast: this sample's, or (smoothing) the average over the samples
  // of one contact that stays at its point. Every pure force through a point p has m = p x f,
  // linear in f, so the average of such wrenches is one too, through the same p, whatever the
  // force did: exact for a contact at rest on its link, while the noise averages out. The
  // average is kept in the located body's frame, so it follows the link when the robot moves.
  // It goes on while this sample passes through the point located in the last one (within
  // consistency_tolerance, a moment) and starts again from this sample otherwise.
  Vec6 w = residual_base;
  if (options_.smoothing > 0.0 && slot.averaged > 0 && slot.has_last && t > slot.last_t &&
      t - slot.last_t <= options_.memory) {
    const Transform& Xl = data.X_base_body[static_cast<std::size_t>(slot.last_body)];
    const Vec3 c = Xl.Apply(slot.last_point_body);
    if ((residual_base.tail<3>() - c.cross(f_sample)).norm() <= options_.consistency_tolerance) {
      const Vec6 mean = Xl.ForceToParent(slot.average_body);
      const double gain = std::max(1.0 / (slot.averaged + 1.0),
                                   std::min(1.0, (t - slot.last_t) / options_.smoothing));
      w = mean + gain * (residual_base - mean);
      slot.averaged = std::min(slot.averaged + 1, 1 << 30);
    } else {
      slot.averaged = 1;  // another point: this sample alone
    }
  } else {
    slot.averaged = 1;  // this sample alone
  }
  const Vec3 f = w.head<3>();
  const Vec3 m = w.tail<3>();
  const double fn = f.norm();
  out->moment_error = fn > 0.0 ? std::abs(m.dot(f)) / fn : 0.0;
  if (!(fn > 0.0) || !(out->moment_error <= options_.consistency_tolerance)) {
    out->status = LocationStatus::kNotPoint;
    slot.averaged = 0;
    return;
  }
  // The line of action in base coordinates: the point nearest the base origin, direction f.
  const Vec3 d = f / fn;
  const Vec3 p0 = f.cross(m) / (fn * fn);
  const LinkSurfaces& surfaces = *options_.surfaces;
  // Every entry of the line into a link surface with the force inside the friction cone, in
  // the order along the force (a link the line enters twice, as a concave thigh, has two).
  struct Entry {
    double t = 0.0;
    double cos = 0.0;  // -d . n
    BodyIndex body = kNone;
    FrameIndex link = kNone;
    int surface = -1;  // index into surfaces.links
    Vec3 point = Vec3::Zero();  // body frame
  };
  std::array<Entry, kMaxEntries> entries{};
  const double min_cos = std::cos(options_.friction_angle_deg * 3.14159265358979323846 / 180.0);
  int count = 0;
  for (std::size_t k = 0; k < slot.bodies.size(); ++k) {
    const BodyIndex b = slot.bodies[k];
    const Transform& X = data.X_base_body[static_cast<std::size_t>(b)];
    const Vec3 p0_b = X.R.transpose() * (p0 - X.p);
    const Vec3 d_b = X.R.transpose() * d;
    for (int si : slot.surfaces[k]) {
      const LinkSurface& s = surfaces.links[static_cast<std::size_t>(si)];
      ForEachCrossing<true>(
          s, p0_b, d_b, -std::numeric_limits<double>::infinity(),
          [] { return std::numeric_limits<double>::infinity(); },
          [&](int tri, double te, double dn, double u, double v) {
            double cos_entry = -dn;
            if (cos_entry < min_cos) {
              // Outside the friction cone, unless the line is within kEdgeBand of an edge
              // whose other triangle's normal has the force inside its cone: at an edge the
              // surface's normals are both sides', and a tessellated surface is one
              // triangle off within the line's noise.
              cos_entry = EdgeNeighbourCos(s, tri, d_b, u, v, min_cos);
              if (cos_entry < min_cos) {
                return;
              }
            }
            // One entry per point: a line through an edge or vertex hits each triangle there.
            for (int i = 0; i < count; ++i) {
              Entry& same = entries[static_cast<std::size_t>(i)];
              if (same.surface == si && std::abs(same.t - te) <= kSamePoint) {
                same.cos = std::max(same.cos, cos_entry);
                return;
              }
            }
            // Sorted by t; when full, the last along the force is dropped.
            int at = std::min(count, kMaxEntries - 1);
            if (count == kMaxEntries && te >= entries[static_cast<std::size_t>(at)].t) {
              return;
            }
            while (at > 0 && entries[static_cast<std::size_t>(at - 1)].t > te) {
              entries[static_cast<std::size_t>(at)] = entries[static_cast<std::size_t>(at - 1)];
              --at;
            }
            Entry& e = entries[static_cast<std::size_t>(at)];
            e.t = te;
            e.cos = cos_entry;
            e.body = b;
            e.link = s.frame;
            e.surface = si;
            e.point = p0_b + te * d_b;
            count = std::min(count + 1, kMaxEntries);
          });
    }
  }
  if (count == 0) {
    out->status = LocationStatus::kNotPoint;
    slot.averaged = 0;
    return;
  }
  // Hidden entries: whatever pushes reaches its point from behind, against the force. An entry
  // whose line behind it crosses its own link's surface within `reach` (the far wall of a
  // hollow link, seen from inside its cavity) cannot be pushed along that line and is dropped,
  // unless every entry is hidden (then all stay: the force is somewhere). Another link behind
  // does not hide an entry: a pusher may come past its edge at an angle.
  if (count > 1 && options_.reach > 0.0) {
    constexpr double kOwnTriangle = 1e-5;  // [m] the entry's own triangle (and its neighbours)
    std::array<bool, kMaxEntries> hidden{};
    int hidden_count = 0;
    for (int i = 0; i < count; ++i) {
      const Entry& e = entries[static_cast<std::size_t>(i)];
      const LinkSurface& s = surfaces.links[static_cast<std::size_t>(e.surface)];
      const Transform& X = data.X_base_body[static_cast<std::size_t>(e.body)];
      hidden[static_cast<std::size_t>(i)] =
          CrossesWithin(s, X.R.transpose() * (p0 - X.p), X.R.transpose() * d,
                        e.t - options_.reach, e.t - kOwnTriangle);
      hidden_count += hidden[static_cast<std::size_t>(i)] ? 1 : 0;
    }
    if (hidden_count > 0 && hidden_count < count) {
      int kept = 0;
      for (int i = 0; i < count; ++i) {
        if (!hidden[static_cast<std::size_t>(i)]) {
          entries[static_cast<std::size_t>(kept++)] = entries[static_cast<std::size_t>(i)];
        }
      }
      count = kept;
      out->hidden_count = hidden_count;
    }
  }
  // The rule: the entry nearest the point located within the last `memory` seconds (of a
  // contact not released since), else, over each link's first entry along the force, the most
  // head-on one (the force nearest the inward normal; ties to the first along the force).
  int chosen = 0;
  for (int i = 1; i < count; ++i) {
    bool first_of_link = true;
    for (int k = 0; k < i && first_of_link; ++k) {
      first_of_link = entries[static_cast<std::size_t>(k)].link !=
                      entries[static_cast<std::size_t>(i)].link;
    }
    if (first_of_link &&
        entries[static_cast<std::size_t>(i)].cos > entries[static_cast<std::size_t>(chosen)].cos) {
      chosen = i;
    }
  }
  if (count > 1 && slot.has_last && t - slot.last_t <= options_.memory && t >= slot.last_t) {
    const Transform& Xl = data.X_base_body[static_cast<std::size_t>(slot.last_body)];
    const Vec3 last = Xl.Apply(slot.last_point_body);
    double best = std::numeric_limits<double>::infinity();
    for (int i = 0; i < count; ++i) {
      const Entry& e = entries[static_cast<std::size_t>(i)];
      const double dist = (data.X_base_body[static_cast<std::size_t>(e.body)].Apply(e.point) -
                           last).norm();
      if (dist < best) {
        best = dist;
        chosen = i;
      }
    }
  }
  // The candidate links: the chosen one first, then each other link once, along the force.
  const Entry& pick = entries[static_cast<std::size_t>(chosen)];
  int links = 0;
  out->candidates[static_cast<std::size_t>(links++)] = pick.link;
  for (int i = 0; i < count && links < kMaxCandidates; ++i) {
    const FrameIndex l = entries[static_cast<std::size_t>(i)].link;
    if (std::find(out->candidates.begin(), out->candidates.begin() + links, l) ==
        out->candidates.begin() + links) {
      out->candidates[static_cast<std::size_t>(links++)] = l;
    }
  }
  const FrameIndex link = pick.link;
  const BodyIndex body = pick.body;
  const Vec3& p_body = pick.point;
  const Frame& fr = model_->frames()[static_cast<std::size_t>(link)];
  const Transform& X = data.X_base_body[static_cast<std::size_t>(body)];
  out->status = count > 1 ? LocationStatus::kAmbiguous : LocationStatus::kLocated;
  out->candidate_count = links;
  out->entry_count = count;
  out->link = link;
  out->body = body;
  out->point = fr.X_body_frame.R.transpose() * (p_body - fr.X_body_frame.p);
  out->force = fr.X_body_frame.R.transpose() * (X.R.transpose() * f_sample);
  out->point_base = X.Apply(p_body);
  out->averaged = slot.averaged;
  slot.has_last = true;
  slot.last_t = t;
  slot.last_body = body;
  slot.last_point_body = p_body;
  slot.average_body = X.ForceToChild(w);
}

}  // namespace wbe::core
