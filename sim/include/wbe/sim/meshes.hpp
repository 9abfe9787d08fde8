#pragma once
/// The plant's collision shapes: convex hulls of the URDF's meshes (see docs/sim.md,
/// "Colliders"); the meshes themselves are read by core (wbe/core/mesh.hpp). Setup only.

#include <filesystem>
#include <string>
#include <vector>

#include "wbe/core/mesh.hpp"
#include "wbe/core/spatial.hpp"

namespace wbe::sim {

// The STL reader, the URDF's <collision> elements and mesh URIs live in core (one copy).
using core::MeshError;
using core::ReadBinaryStl;
using core::ReadUrdfCollisions;
using core::ResolveMeshUri;
using core::StlMesh;
using core::UrdfCollision;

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
