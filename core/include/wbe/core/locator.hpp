#pragma once
/// Contact localisation from the F/T sensors (issue 12; docs/localisation.md): with one pure
/// external force on a sub-model, its residual wrench (eq. 6) fixes the force's line of action
/// (points p with p x f = m, which needs m . f ~ 0); the line is intersected with the
/// sub-model's collision surfaces (the URDF's <collision> meshes) and the entry points, where
/// the force pushes into the surface (f . n < 0), are the candidates.
///
/// Setup: LoadLinkSurfaces and ContactLocator's constructor allocate and throw (MeshError
/// naming the link and the file; LocatorError naming the sub-model). Cycle: Locate never
/// allocates, throws or locks.

#include <array>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "wbe/core/dynamics.hpp"
#include "wbe/core/model.hpp"

namespace wbe::core {

/// One link's collision surface: triangles in its body's frame, with a bounding-volume tree.
struct LinkSurface {
  std::string link;  ///< the URDF link
  FrameIndex frame = kNone;
  BodyIndex body = kNone;
  Transform X_body_link;                   ///< the link frame in its body
  std::vector<std::filesystem::path> files;  ///< the meshes it was read from
  std::vector<Vec3> vertices;              ///< 3 per triangle, body frame [m]
  std::vector<Vec3> normals;               ///< per triangle, outward unit normal, body frame
  /// 3 per triangle: the triangle across edge k (its vertices k and k + 1, equal positions),
  /// -1 at a border or where more than two triangles share the edge.
  std::vector<int> neighbours;
  /// A node of the tree: a box (body frame) over `count` triangles from `first` in `order`
  /// (a leaf), or over its two children `first` and `first + 1` (count == 0).
  struct Node {
    Vec3 min = Vec3::Zero();
    Vec3 max = Vec3::Zero();
    int first = 0;
    int count = 0;
  };
  std::vector<Node> nodes;  ///< nodes[0] the root
  std::vector<int> order;   ///< triangle indices, grouped by leaf
  [[nodiscard]] int triangles() const { return static_cast<int>(normals.size()); }
};

/// The collision surfaces of a model's links, loaded once (setup) and shared read-only.
struct LinkSurfaces {
  std::vector<LinkSurface> links;  ///< links with collision geometry, URDF link-name order
  /// Model links (frames) without any <collision> element: never candidates (listed at setup).
  std::vector<std::string> without_geometry;
  /// Index into `links` per model frame; -1 when the frame has no surface.
  std::vector<int> surface_of_frame;
};

/// Setup: the <collision> geometry of every link of `model` from the URDF file `urdf`, in each
/// link's body frame (the element's <origin> and <mesh scale> applied), meshes resolved with
/// ResolveMeshUri(uri, urdf, package_roots) as the plant does. Boxes, cylinders and spheres
/// become triangle meshes. Throws MeshError naming the link and the file when a mesh is
/// missing or unreadable, or when the URDF cannot be parsed.
LinkSurfaces LoadLinkSurfaces(const Model& model, const std::filesystem::path& urdf,
                              const std::vector<std::filesystem::path>& package_roots = {});
/// Setup: adds one surface from triangles given in the link frame (3 vertices each; tests,
/// primitives). The outward normals follow the winding, made outward by the signed volume.
void AddLinkSurface(const Model& model, const std::string& link, std::vector<Vec3> triangles,
                    LinkSurfaces* surfaces);

class LocatorError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// What the locator concluded for one sub-model in one sample.
enum class LocationStatus {
  kNoForce,  ///< "none": residual force below min_force (nothing touches), or withheld
  kLocated,    ///< one candidate link
  kAmbiguous,  ///< several links fit; the chosen one by the rule, all in `candidates`
  kNotPoint,   ///< no single point force explains the residual: m . f too large, or no entry
};
/// none, located, ambiguous, not_point (the one table: wire_names.hpp).
std::string_view ToString(LocationStatus status);

/// The thresholds of the locator (config `estimator.localisation`, docs/config.md).
struct LocalisationOptions {
  /// The surfaces; null: localisation off.
  std::shared_ptr<const LinkSurfaces> surfaces;
  /// Sub-models to localise, by name (Model::submodels()[i].name); only those whose other
  /// contacts are known or absent qualify (docs/localisation.md).
  std::vector<std::string> sub_models;
  /// A residual force below this is "nothing touches" [N].
  double min_force = 1.0;
  /// The largest |m . f| / |f| (the moment about the line of action, point-independent) a
  /// pure force may show [N m].
  double consistency_tolerance = 0.02;
  /// A contact force lies in its friction cone: a candidate whose entry has an angle between
  /// the force and the inward normal above this is dropped [deg] (45: friction coefficient 1).
  double friction_angle_deg = 45.0;
  /// Within this time [s] after a located contact, and while the contact is not released (a
  /// sample below min_force forgets it), an ambiguous sample picks the entry nearest that
  /// contact's point; otherwise the most head-on entry (the force nearest its inward normal).
  double memory = 0.5;
  /// [m] Whatever pushes reaches its point from behind, along the force's line: when the line
  /// has several entries, one whose line behind it crosses its own link's surface within this
  /// length is hidden (the far wall of a hollow link, seen from inside its cavity) and
  /// dropped, unless every entry is. 0: no entry is hidden.
  double reach = 0.05;
  /// [s] The line of a contact that stays at its point is cast from its residual averaged over
  /// the contact's samples (the mean until it holds smoothing / period samples, then a
  /// first-order filter of this time constant); a sample that does not pass through the point
  /// located in the last one starts the average again. 0: each sample on its own.
  double smoothing = 0.02;
};
/// Setup: the thresholds from the configured F/T noise: per-axis standard deviations of force
/// [N] and moment [N m], and `lever` [m], the largest distance from a sensor to a point of its
/// sub-models. min_force = max(0.5, 10 sigma_f); tolerance = 0.01 + 5 (sigma_m + lever sigma_f).
void ThresholdsFromNoise(double force_stddev, double moment_stddev, double lever,
                         LocalisationOptions* options);

inline constexpr int kMaxCandidates = 8;
/// Entries of one line kept per sample (the first along the force when there are more).
inline constexpr int kMaxEntries = 32;

/// One localised sub-model's result in one sample (preallocated; no allocation to fill).
struct LocatedContact {
  SubModelIndex sub_model = kNone;
  LocationStatus status = LocationStatus::kNoForce;
  FrameIndex link = kNone;  ///< the chosen link's frame (located / ambiguous)
  BodyIndex body = kNone;   ///< its body
  Vec3 point = Vec3::Zero();  ///< on the link's surface, link frame [m]
  Vec3 force = Vec3::Zero();  ///< the environment's force there, link frame [N]
  Vec3 point_base = Vec3::Zero();  ///< the same point, base coordinates [m]
  Vec3 force_base = Vec3::Zero();  ///< the same force, base coordinates [N]
  double moment_error = 0.0;       ///< |m . f| / |f| [N m]
  int candidate_count = 0;
  std::array<FrameIndex, kMaxCandidates> candidates{};  ///< links that fit, the chosen first
  /// Entries of the line inside the friction cone and not hidden (several on one link: still
  /// ambiguous).
  int entry_count = 0;
  /// Entries inside the friction cone dropped as hidden (LocalisationOptions::reach).
  int hidden_count = 0;
  /// Samples in the average whose line was cast (1: this sample's alone; smoothing).
  int averaged = 0;
};

/// The locator of a set of sub-models over shared surfaces; holds the memory of the last
/// located point per sub-model.
class ContactLocator {
 public:
  /// Setup: throws LocatorError for an unknown or repeated sub-model name (listing the
  /// model's sub-models) or a sub-model without any surface.
  ContactLocator(const Model& model, const LocalisationOptions& options);

  /// The localised sub-models, ascending; EstimatorOutput::located is in this order.
  [[nodiscard]] const std::vector<SubModelIndex>& sub_models() const { return sub_models_; }
  /// Slot of sub-model s in sub_models(), or -1.
  [[nodiscard]] int SlotOf(SubModelIndex s) const;
  [[nodiscard]] const LocalisationOptions& options() const { return options_; }

  /// Cycle: locates slot `slot`'s contact at time t [s] from its residual (eq. 6, the
  /// environment's wrench on the sub-model at the base origin, base coordinates [N; N m]) with
  /// the body poses of `data` (X_base_body of the sample).
  void Locate(int slot, const Data& data, const Vec6& residual_base, double t,
              LocatedContact* out);
  /// Cycle: forget the remembered points.
  void Reset();

 private:
  struct Slot {
    SubModelIndex sub_model = kNone;
    std::vector<BodyIndex> bodies;           ///< bodies with surfaces
    std::vector<std::vector<int>> surfaces;  ///< per body: indices into surfaces->links
    bool has_last = false;
    double last_t = 0.0;
    BodyIndex last_body = kNone;
    Vec3 last_point_body = Vec3::Zero();
    int averaged = 0;                   ///< samples in the average (0: none)
    Vec6 average_body = Vec6::Zero();   ///< the averaged residual, last_body's frame
  };
  const Model* model_;
  LocalisationOptions options_;
  std::vector<SubModelIndex> sub_models_;
  std::vector<int> slot_of_;
  std::vector<Slot> slots_;
};

/// Cycle: the first entry of the line p0 + t d (body frame, d unit) into `surface`: smallest t
/// over triangles with d . n < 0, and (when given) -d . n there. Returns false when the line
/// enters nowhere.
bool FirstEntry(const LinkSurface& surface, const Vec3& p0, const Vec3& d, double* t_entry,
                double* cos_entry = nullptr);
/// Cycle: whether the line p0 + t d (body frame, d unit) crosses any triangle of `surface`
/// (entering or leaving) at some t in [t_min, t_max].
bool CrossesWithin(const LinkSurface& surface, const Vec3& p0, const Vec3& d, double t_min,
                   double t_max);

}  // namespace wbe::core
