#include "wbe/sim/meshes.hpp"

#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>

namespace wbe::sim {

using core::Transform;
using core::Vec3;

namespace {

constexpr std::int64_t kStlHeader = 80;
constexpr std::int64_t kStlTriangle = 50;  // normal, 3 vertices (12 floats), attribute (2)

float ReadFloat(const unsigned char* p) {
  // STL is little-endian; so is every platform wbe builds on (checked below).
  float value = 0.0F;
  std::memcpy(&value, p, sizeof(value));
  return value;
}

std::string Str(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

Transform ToTransform(const urdf::Pose& pose) {
  const Eigen::Quaterniond q(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z);
  return {q.normalized().toRotationMatrix(),
          Vec3(pose.position.x, pose.position.y, pose.position.z)};
}

}  // namespace

static_assert(std::endian::native == std::endian::little,
              "ReadBinaryStl reads little-endian floats directly");

StlMesh ReadBinaryStl(const std::filesystem::path& file) {
  const std::string who = file.string() + ": ";
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    throw MeshError(who + "cannot open the STL file");
  }
  std::error_code ec;
  const auto size = static_cast<std::int64_t>(std::filesystem::file_size(file, ec));
  if (ec) {
    throw MeshError(who + "cannot read the STL file's size: " + ec.message());
  }
  if (size < kStlHeader + 4) {
    throw MeshError(who + "not a binary STL: " + std::to_string(size) +
                    " bytes, shorter than the 84-byte header");
  }
  std::vector<unsigned char> bytes(static_cast<std::size_t>(size));
  if (!in.read(reinterpret_cast<char*>(bytes.data()), size)) {
    throw MeshError(who + "cannot read " + std::to_string(size) + " bytes");
  }
  std::uint32_t count = 0;
  std::memcpy(&count, bytes.data() + kStlHeader, sizeof(count));
  const std::int64_t expected = kStlHeader + 4 + kStlTriangle * static_cast<std::int64_t>(count);
  if (size != expected) {
    const bool ascii = std::memcmp(bytes.data(), "solid", 5) == 0;
    throw MeshError(who +
                    (ascii ? "an ASCII STL (starts with 'solid' and its size does not fit "
                             "the binary layout); only binary STL is supported: "
                           : "not a valid binary STL: ") +
                    "it declares " + std::to_string(count) + " triangles, which take " +
                    std::to_string(expected) + " bytes, but the file has " + std::to_string(size));
  }
  if (count == 0) {
    throw MeshError(who + "the STL has no triangle");
  }
  StlMesh mesh;
  mesh.triangles = count;
  mesh.vertices.reserve(3 * static_cast<std::size_t>(count));
  mesh.min.setConstant(std::numeric_limits<double>::infinity());
  mesh.max.setConstant(-std::numeric_limits<double>::infinity());
  for (std::int64_t t = 0; t < static_cast<std::int64_t>(count); ++t) {
    const unsigned char* tri = bytes.data() + kStlHeader + 4 + kStlTriangle * t;
    for (int v = 0; v < 3; ++v) {
      const unsigned char* p = tri + 12 + 12 * v;  // after the facet normal
      const Vec3 x(ReadFloat(p), ReadFloat(p + 4), ReadFloat(p + 8));
      if (!x.allFinite()) {
        throw MeshError(who + "triangle " + std::to_string(t) + " (of " + std::to_string(count) +
                        "), vertex " + std::to_string(v) + " is not finite");
      }
      mesh.vertices.push_back(x);
      mesh.min = mesh.min.cwiseMin(x);
      mesh.max = mesh.max.cwiseMax(x);
    }
  }
  return mesh;
}

std::vector<UrdfCollision> ReadUrdfCollisions(const std::filesystem::path& urdf) {
  std::ifstream in(urdf, std::ios::binary);
  if (!in) {
    throw MeshError(urdf.string() + ": cannot open the URDF file");
  }
  std::ostringstream text;
  text << in.rdbuf();
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(text.str());
  } catch (const std::exception& e) {
    throw MeshError(urdf.string() + ": urdfdom: " + e.what());
  }
  if (!model) {
    throw MeshError(urdf.string() + ": urdfdom could not parse the URDF");
  }
  std::vector<UrdfCollision> out;
  for (const auto& [name, link] : model->links_) {  // std::map: name order
    for (const auto& collision : link->collision_array) {
      if (!collision || !collision->geometry) {
        continue;  // urdfdom drops a <collision> without <geometry> with its own error
      }
      UrdfCollision c;
      c.link = name;
      if (link->inertial) {
        const urdf::Inertial& inertial = *link->inertial;
        c.mass = inertial.mass;
        c.X_link_inertial = ToTransform(inertial.origin);
        c.inertia << inertial.ixx, inertial.ixy, inertial.ixz, inertial.ixy, inertial.iyy,
            inertial.iyz, inertial.ixz, inertial.iyz, inertial.izz;
      }
      c.X_link_geometry = ToTransform(collision->origin);
      const urdf::Geometry& g = *collision->geometry;
      switch (g.type) {
        case urdf::Geometry::MESH: {
          const auto& mesh = static_cast<const urdf::Mesh&>(g);
          c.kind = UrdfCollision::Kind::kMesh;
          c.uri = mesh.filename;
          c.scale = Vec3(mesh.scale.x, mesh.scale.y, mesh.scale.z);
          if (!c.scale.allFinite() || !(c.scale.cwiseAbs().minCoeff() > 0.0)) {
            throw MeshError(urdf.string() + ": link '" + name + "': <mesh scale> must be finite " +
                            "and non-zero, got " + Str(c.scale.x()) + " " + Str(c.scale.y()) + " " +
                            Str(c.scale.z()));
          }
          break;
        }
        case urdf::Geometry::BOX: {
          const auto& box = static_cast<const urdf::Box&>(g);
          c.kind = UrdfCollision::Kind::kBox;
          c.size = Vec3(box.dim.x, box.dim.y, box.dim.z);
          break;
        }
        case urdf::Geometry::SPHERE:
          c.kind = UrdfCollision::Kind::kSphere;
          c.radius = static_cast<const urdf::Sphere&>(g).radius;
          break;
        case urdf::Geometry::CYLINDER: {
          const auto& cyl = static_cast<const urdf::Cylinder&>(g);
          c.kind = UrdfCollision::Kind::kCylinder;
          c.radius = cyl.radius;
          c.length = cyl.length;
          break;
        }
        default:
          continue;
      }
      out.push_back(std::move(c));
    }
  }
  return out;
}

std::filesystem::path ResolveMeshUri(const std::string& uri, const std::filesystem::path& urdf,
                                     const std::vector<std::filesystem::path>& package_roots) {
  namespace fs = std::filesystem;
  const fs::path urdf_dir = fs::absolute(urdf).parent_path();
  constexpr std::string_view kPackage = "package://";
  constexpr std::string_view kFile = "file://";
  if (uri.starts_with(kFile)) {
    return fs::path(uri.substr(kFile.size()));
  }
  if (!uri.starts_with(kPackage)) {
    const fs::path p(uri);
    return p.is_absolute() ? p : urdf_dir / p;
  }
  const std::string rest = uri.substr(kPackage.size());
  const auto slash = rest.find('/');
  if (slash == std::string::npos || slash == 0) {
    throw MeshError("mesh URI '" + uri + "' (in " + urdf.string() +
                    "): expected package://PACKAGE/path");
  }
  const std::string package = rest.substr(0, slash);
  const fs::path relative = rest.substr(slash + 1);
  std::vector<fs::path> roots;
  for (fs::path dir = urdf_dir; !dir.empty(); dir = dir.parent_path()) {
    if (dir.filename() == package) {
      roots.push_back(dir);
    }
    roots.push_back(dir / package);
    roots.push_back(dir / "share" / package);
    if (dir == dir.parent_path()) {
      break;
    }
  }
  for (const fs::path& root : package_roots) {
    roots.push_back(root / package);
  }
  std::string tried;
  for (const fs::path& root : roots) {
    const fs::path candidate = root / relative;
    std::error_code ec;
    if (fs::is_regular_file(candidate, ec)) {
      return candidate;
    }
    if (tried.size() < 2000) {
      tried += "\n  " + candidate.string();
    }
  }
  throw MeshError("mesh URI '" + uri + "' (in " + urdf.string() + "): not found; tried:" + tried);
}

std::vector<Vec3> ReducedHullPoints(const std::vector<Vec3>& points, int directions) {
  if (points.empty()) {
    return {};
  }
  // The six axes first (they fix the bounding box), then a Fibonacci spiral over the sphere.
  std::vector<Vec3> dirs = {Vec3::UnitX(),  -Vec3::UnitX(), Vec3::UnitY(),
                            -Vec3::UnitY(), Vec3::UnitZ(),  -Vec3::UnitZ()};
  const int n = std::max(directions - 6, 0);
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / n;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    dirs.emplace_back(r * std::cos(golden * i), r * std::sin(golden * i), z);
  }
  std::vector<std::size_t> chosen;
  chosen.reserve(dirs.size());
  for (const Vec3& d : dirs) {
    std::size_t best = 0;
    double best_value = points[0].dot(d);
    for (std::size_t k = 1; k < points.size(); ++k) {
      const double value = points[k].dot(d);
      if (value > best_value) {
        best_value = value;
        best = k;
      }
    }
    chosen.push_back(best);
  }
  std::sort(chosen.begin(), chosen.end());
  chosen.erase(std::unique(chosen.begin(), chosen.end()), chosen.end());
  std::vector<Vec3> out;
  out.reserve(chosen.size());
  for (std::size_t k : chosen) {
    out.push_back(points[k]);
  }
  return out;
}

}  // namespace wbe::sim
