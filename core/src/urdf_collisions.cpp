// A URDF's <collision> elements (urdfdom) and mesh URIs resolved to files.

#include <urdf_parser/urdf_parser.h>

#include <fstream>
#include <sstream>

#include "urdf_loader.hpp"
#include "wbe/core/mesh.hpp"

namespace wbe::core {

namespace {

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

std::vector<UrdfCollision> ReadUrdfCollisions(const std::filesystem::path& urdf) {
  std::ifstream in(urdf, std::ios::binary);
  if (!in) {
    throw MeshError(urdf.string() + ": cannot open the URDF file");
  }
  std::ostringstream text;
  text << in.rdbuf();
  urdf::ModelInterfaceSharedPtr model;
  try {
    detail::CheckUrdfText(text.str(), urdf.string());  // what urdfdom must not be given
  } catch (const ModelError& e) {
    throw MeshError(e.what());
  }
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

}  // namespace wbe::core
