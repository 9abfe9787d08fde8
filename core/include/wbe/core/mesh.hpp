#pragma once
/// Collision geometry from the URDF: binary STL meshes, <collision> elements and `package://`
/// URIs, shared by the plant's colliders (wbe::sim) and the contact locator (locator.hpp).
/// Everything here is *setup*: it allocates and throws MeshError naming the file (and the
/// link, where one is involved).

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "wbe/core/spatial.hpp"

namespace wbe::core {

/// A defect in a mesh file, a URDF's collision element or a mesh URI; what() names the file.
class MeshError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A triangle soup read from a binary STL file, in the file's units.
struct StlMesh {
  std::vector<Vec3> vertices;  ///< 3 per triangle, in file order
  std::int64_t triangles = 0;
  Vec3 min = Vec3::Zero();  ///< bounding box of the vertices
  Vec3 max = Vec3::Zero();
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
  Transform X_link_geometry;  ///< the element's <origin> in the link frame
  // kMesh
  std::string uri;                        ///< as written in the URDF
  Vec3 scale = Vec3::Ones();  ///< <mesh scale>
  // kBox: full edge lengths; kSphere: radius; kCylinder: radius and length (along z)
  Vec3 size = Vec3::Zero();
  double radius = 0.0;
  double length = 0.0;
  // the link's <inertial> (mass 0 when it has none), for the fallback box
  double mass = 0.0;
  Transform X_link_inertial;
  Mat3 inertia = Mat3::Zero();  ///< about the COM, in the inertial frame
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

}  // namespace wbe::core
