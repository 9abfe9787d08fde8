#pragma once
/// Collision geometry from the URDF: binary STL meshes, their convex hulls, `package://` URIs
/// (see docs/sim.md, "Colliders"). Everything here is *setup*: it allocates and throws
/// MeshError naming the file (and the link, where one is involved).

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "wbe/core/spatial.hpp"

namespace wbe::sim {

/// A defect in a mesh file, a URDF's collision element or a mesh URI; what() names the file.
class MeshError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A triangle soup read from a binary STL file, in the file's units.
struct StlMesh {
  std::vector<core::Vec3> vertices;  ///< 3 per triangle, in file order
  std::int64_t triangles = 0;
  core::Vec3 min = core::Vec3::Zero();  ///< bounding box of the vertices
  core::Vec3 max = core::Vec3::Zero();
};

/// Setup: reads a binary STL (80-byte header, uint32 count, 50 bytes per triangle). Throws
/// MeshError naming the file when it cannot be opened, is shorter than 84 bytes, its size is
/// not 84 + 50 n for the count n it declares (an ASCII STL is named as such), it has no
/// triangle, or a vertex is not finite (naming the triangle).
StlMesh ReadBinaryStl(const std::filesystem::path& file);

/// One <collision> element of a URDF link.
struct UrdfCollision {
  enum class Kind { kMesh, kBox, kSphere, kCylinder };
  std::string link;
  Kind kind = Kind::kMesh;
  core::Transform X_link_geometry;  ///< the element's <origin> in the link frame
  // kMesh
  std::string uri;                        ///< as written in the URDF
  core::Vec3 scale = core::Vec3::Ones();  ///< <mesh scale>
  // kBox: full edge lengths; kSphere: radius; kCylinder: radius and length (along z)
  core::Vec3 size = core::Vec3::Zero();
  double radius = 0.0;
  double length = 0.0;
  // the link's <inertial> (mass 0 when it has none), for the fallback box
  double mass = 0.0;
  core::Transform X_link_inertial;
  core::Mat3 inertia = core::Mat3::Zero();  ///< about the COM, in the inertial frame
};

/// Setup: every <collision> element of every link of a URDF file, in link-name order then
/// document order, read with urdfdom. Throws MeshError naming the file if it cannot be parsed.
std::vector<UrdfCollision> ReadUrdfCollisions(const std::filesystem::path& urdf);

/// Setup: the file a mesh URI names. `package://PKG/rest` is looked for beside the URDF's
/// ancestors (an ancestor named PKG, or PKG or share/PKG inside an ancestor; this finds the
/// meshes of an installed icub-models tree) and then as `<root>/PKG/rest` for each of
/// `package_roots` in order (directories holding packages, e.g. `<prefix>/share`, given by the
/// application); `file://` URIs and absolute paths are used as they are; a relative path is
/// relative to the URDF's directory. Throws MeshError naming the URI and every place tried.
std::filesystem::path ResolveMeshUri(const std::string& uri, const std::filesystem::path& urdf,
                                     const std::vector<std::filesystem::path>& package_roots = {});

/// Setup: a reduced convex hull of a point cloud: the support point (the point farthest along
/// the direction; ties to the lowest index) for each of `directions` directions spread over
/// the sphere, always including ±x, ±y and ±z, without duplicates, in ascending point order.
/// Every returned point is a point of the input and a vertex of its convex hull, and the
/// returned set has exactly the input's axis-aligned bounding box.
std::vector<core::Vec3> ReducedHullPoints(const std::vector<core::Vec3>& points,
                                          int directions = 128);

/// The collision shape made for a link (Plant::colliders()).
struct LinkCollider {
  enum class Kind {
    kMeshHull,     ///< convex hull of the link's STL mesh
    kFallbackBox,  ///< box with the link's inertia (mesh missing or unreadable)
    kBox,          ///< URDF <box>, or a scenario box
    kSphere,
    kCylinder,
  };
  std::string link;  ///< URDF link (or the scenario box's frame)
  int body = -1;     ///< core body the shape is attached to
  Kind kind = Kind::kMeshHull;
  std::filesystem::path mesh;  ///< the resolved mesh file (kMeshHull, and the failed one)
  /// Pose of the shape's frame in the core body frame (for a hull: the scaled mesh frame).
  core::Transform X_body_shape;
  /// kMeshHull: the hull's points in the shape frame [m] (scaled); they span exactly the
  /// mesh's bounding box times the scale.
  std::vector<core::Vec3> hull_points;
  core::Vec3 box_size = core::Vec3::Zero();  ///< kBox, kFallbackBox: full edge lengths [m]
  double radius = 0.0;                       ///< kSphere, kCylinder
  double length = 0.0;                       ///< kCylinder
};

}  // namespace wbe::sim
