// Setup: the links' collision surfaces for the contact locator: the URDF's <collision>
// elements (urdf_collisions.cpp), meshes read by the one STL reader (stl.cpp), put in body
// frames, outward normals, and one bounding-volume tree per link.

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <numeric>

#include "wbe/core/locator.hpp"
#include "wbe/core/mesh.hpp"

namespace wbe::core {

namespace {

constexpr int kLeafSize = 4;

/// Box primitive (full edge lengths) as 12 triangles, counter-clockwise seen from outside.
std::vector<Vec3> BoxTriangles(const Vec3& size) {
  const Vec3 h = 0.5 * size;
  std::vector<Vec3> out;
  for (int axis = 0; axis < 3; ++axis) {
    for (double side : {-1.0, 1.0}) {
      const int u = (axis + 1) % 3;
      const int v = (axis + 2) % 3;
      auto corner = [&](double a, double b) {
        Vec3 p;
        p[axis] = side * h[axis];
        p[u] = a * h[u];
        p[v] = b * h[v];
        return p;
      };
      const Vec3 c00 = corner(-1, -1), c10 = corner(1, -1), c11 = corner(1, 1),
                 c01 = corner(-1, 1);
      // (u x v) = axis direction; flip the winding on the negative side.
      if (side > 0) {
        out.insert(out.end(), {c00, c10, c11, c00, c11, c01});
      } else {
        out.insert(out.end(), {c00, c11, c10, c00, c01, c11});
      }
    }
  }
  return out;
}

/// Cylinder along z (radius, length) as a 32-sided prism with caps.
std::vector<Vec3> CylinderTriangles(double radius, double length) {
  constexpr int kSides = 32;
  std::vector<Vec3> out;
  const double z = 0.5 * length;
  for (int i = 0; i < kSides; ++i) {
    const double a0 = 2.0 * std::numbers::pi * i / kSides;
    const double a1 = 2.0 * std::numbers::pi * (i + 1) / kSides;
    const Vec3 b0(radius * std::cos(a0), radius * std::sin(a0), -z);
    const Vec3 b1(radius * std::cos(a1), radius * std::sin(a1), -z);
    const Vec3 t0(b0.x(), b0.y(), z), t1(b1.x(), b1.y(), z);
    out.insert(out.end(), {b0, b1, t1, b0, t1, t0});
    out.insert(out.end(), {Vec3(0, 0, z), t0, t1});
    out.insert(out.end(), {Vec3(0, 0, -z), b1, b0});
  }
  return out;
}

/// Sphere as a latitude-longitude mesh (16 x 32).
std::vector<Vec3> SphereTriangles(double radius) {
  constexpr int kRings = 16;
  constexpr int kSides = 32;
  auto at = [&](int ring, int side) {
    const double th = std::numbers::pi * ring / kRings;
    const double ph = 2.0 * std::numbers::pi * side / kSides;
    return Vec3(radius * std::sin(th) * std::cos(ph), radius * std::sin(th) * std::sin(ph),
                radius * std::cos(th));
  };
  std::vector<Vec3> out;
  for (int r = 0; r < kRings; ++r) {
    for (int s = 0; s < kSides; ++s) {
      const Vec3 a = at(r, s), b = at(r + 1, s), c = at(r + 1, s + 1), d = at(r, s + 1);
      if (r > 0) {
        out.insert(out.end(), {a, b, d});
      }
      if (r < kRings - 1) {
        out.insert(out.end(), {b, c, d});
      }
    }
  }
  return out;
}

/// Builds node `at` over order[first, first + count) by median split on the longest axis of
/// the centroids.
void BuildNode(LinkSurface* s, const std::vector<Vec3>& centroid, int at, int first, int count) {
  LinkSurface::Node& node = s->nodes[static_cast<std::size_t>(at)];
  node.min.setConstant(std::numeric_limits<double>::infinity());
  node.max.setConstant(-std::numeric_limits<double>::infinity());
  Vec3 cmin = node.min, cmax = node.max;
  for (int i = first; i < first + count; ++i) {
    const int t = s->order[static_cast<std::size_t>(i)];
    for (int v = 0; v < 3; ++v) {
      const Vec3& x = s->vertices[static_cast<std::size_t>(3 * t + v)];
      node.min = node.min.cwiseMin(x);
      node.max = node.max.cwiseMax(x);
    }
    cmin = cmin.cwiseMin(centroid[static_cast<std::size_t>(t)]);
    cmax = cmax.cwiseMax(centroid[static_cast<std::size_t>(t)]);
  }
  if (count <= kLeafSize) {
    node.first = first;
    node.count = count;
    return;
  }
  int axis = 0;
  (cmax - cmin).maxCoeff(&axis);
  const int half = count / 2;
  auto begin = s->order.begin() + first;
  std::nth_element(begin, begin + half, begin + count, [&](int a, int b) {
    return centroid[static_cast<std::size_t>(a)][axis] < centroid[static_cast<std::size_t>(b)][axis];
  });
  const int left = static_cast<int>(s->nodes.size());
  s->nodes.emplace_back();
  s->nodes.emplace_back();
  s->nodes[static_cast<std::size_t>(at)].first = left;  // `node` may dangle after emplace
  s->nodes[static_cast<std::size_t>(at)].count = 0;
  BuildNode(s, centroid, left, first, half);
  BuildNode(s, centroid, left + 1, first + half, count - half);
}

/// Normals from the winding, flipped when the signed volume is negative (inside-out files and
/// mirroring scales); degenerate triangles get a zero normal and never match.
void FinishSurface(LinkSurface* s) {
  const int n = static_cast<int>(s->vertices.size() / 3);
  s->normals.assign(static_cast<std::size_t>(n), Vec3::Zero());
  double volume = 0.0;
  for (int t = 0; t < n; ++t) {
    const Vec3& a = s->vertices[static_cast<std::size_t>(3 * t)];
    const Vec3& b = s->vertices[static_cast<std::size_t>(3 * t + 1)];
    const Vec3& c = s->vertices[static_cast<std::size_t>(3 * t + 2)];
    const Vec3 cr = (b - a).cross(c - a);
    const double len = cr.norm();
    if (len > 1e-18) {
      s->normals[static_cast<std::size_t>(t)] = cr / len;
    }
    volume += a.dot(b.cross(c)) / 6.0;
  }
  if (volume < 0.0) {
    for (Vec3& nrm : s->normals) {
      nrm = -nrm;
    }
  }
  // Edge neighbours: edges keyed by their two end points (the lesser first), sorted; a key
  // shared by exactly two triangles joins them.
  struct EdgeKey {
    std::array<double, 6> key;
    int slot;  // 3 * triangle + edge
  };
  std::vector<EdgeKey> edges;
  edges.reserve(static_cast<std::size_t>(3 * n));
  for (int t = 0; t < n; ++t) {
    for (int k = 0; k < 3; ++k) {
      const Vec3& a = s->vertices[static_cast<std::size_t>(3 * t + k)];
      const Vec3& b = s->vertices[static_cast<std::size_t>(3 * t + (k + 1) % 3)];
      const bool a_first = std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
      const Vec3& lo = a_first ? a : b;
      const Vec3& hi = a_first ? b : a;
      edges.push_back({{lo.x(), lo.y(), lo.z(), hi.x(), hi.y(), hi.z()}, 3 * t + k});
    }
  }
  std::sort(edges.begin(), edges.end(),
            [](const EdgeKey& x, const EdgeKey& y) { return x.key < y.key; });
  s->neighbours.assign(static_cast<std::size_t>(3 * n), -1);
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i + 1;
    while (j < edges.size() && edges[j].key == edges[i].key) {
      ++j;
    }
    if (j - i == 2) {
      s->neighbours[static_cast<std::size_t>(edges[i].slot)] = edges[i + 1].slot / 3;
      s->neighbours[static_cast<std::size_t>(edges[i + 1].slot)] = edges[i].slot / 3;
    }
    i = j;
  }
  std::vector<Vec3> centroid(static_cast<std::size_t>(n));
  for (int t = 0; t < n; ++t) {
    centroid[static_cast<std::size_t>(t)] =
        (s->vertices[static_cast<std::size_t>(3 * t)] +
         s->vertices[static_cast<std::size_t>(3 * t + 1)] +
         s->vertices[static_cast<std::size_t>(3 * t + 2)]) /
        3.0;
  }
  s->order.resize(static_cast<std::size_t>(n));
  std::iota(s->order.begin(), s->order.end(), 0);
  s->nodes.clear();
  s->nodes.reserve(static_cast<std::size_t>(2 * n / kLeafSize + 2) * 2);
  s->nodes.emplace_back();
  BuildNode(s, centroid, 0, 0, n);
}

LinkSurface* SurfaceFor(const Model& model, const std::string& link, LinkSurfaces* surfaces) {
  const auto frame = model.FindFrame(link);
  if (!frame) {
    return nullptr;
  }
  if (surfaces->surface_of_frame.size() != model.frames().size()) {
    surfaces->surface_of_frame.assign(model.frames().size(), -1);
  }
  int& index = surfaces->surface_of_frame[static_cast<std::size_t>(*frame)];
  if (index < 0) {
    index = static_cast<int>(surfaces->links.size());
    LinkSurface s;
    s.link = link;
    s.frame = *frame;
    s.body = model.frames()[static_cast<std::size_t>(*frame)].body;
    s.X_body_link = model.frames()[static_cast<std::size_t>(*frame)].X_body_frame;
    surfaces->links.push_back(std::move(s));
  }
  return &surfaces->links[static_cast<std::size_t>(index)];
}

}  // namespace

void AddLinkSurface(const Model& model, const std::string& link, std::vector<Vec3> triangles,
                    LinkSurfaces* surfaces) {
  if (triangles.empty() || triangles.size() % 3 != 0) {
    throw MeshError("link '" + link + "': a surface needs 3 vertices per triangle, got " +
                    std::to_string(triangles.size()));
  }
  LinkSurface* s = SurfaceFor(model, link, surfaces);
  if (s == nullptr) {
    throw MeshError("link '" + link + "' is not a frame of " + model.source());
  }
  for (const Vec3& v : triangles) {
    s->vertices.push_back(s->X_body_link.Apply(v));
  }
  FinishSurface(s);
}

LinkSurfaces LoadLinkSurfaces(const Model& model, const std::filesystem::path& urdf,
                              const std::vector<std::filesystem::path>& package_roots) {
  LinkSurfaces out;
  out.surface_of_frame.assign(model.frames().size(), -1);
  const std::vector<UrdfCollision> collisions = ReadUrdfCollisions(urdf);
  std::vector<char> touched(model.frames().size(), 0);
  for (const UrdfCollision& c : collisions) {
    LinkSurface* s = SurfaceFor(model, c.link, &out);
    if (s == nullptr) {
      continue;  // a link the model does not keep (none in a well-formed URDF)
    }
    touched[static_cast<std::size_t>(s->frame)] = 1;
    std::vector<Vec3> local;  // geometry frame
    switch (c.kind) {
      case UrdfCollision::Kind::kMesh: {
        std::filesystem::path file;
        try {
          file = ResolveMeshUri(c.uri, urdf, package_roots);
          StlMesh mesh = ReadBinaryStl(file);
          for (Vec3& v : mesh.vertices) {
            v = v.cwiseProduct(c.scale);
          }
          local = std::move(mesh.vertices);
        } catch (const MeshError& e) {
          throw MeshError(urdf.string() + ": link '" + c.link + "': collision mesh '" + c.uri +
                          "': " + e.what());
        }
        s->files.push_back(file);
        break;
      }
      case UrdfCollision::Kind::kBox:
        local = BoxTriangles(c.size);
        break;
      case UrdfCollision::Kind::kCylinder:
        local = CylinderTriangles(c.radius, c.length);
        break;
      case UrdfCollision::Kind::kSphere:
        local = SphereTriangles(c.radius);
        break;
    }
    const Transform X_body_geometry = s->X_body_link * c.X_link_geometry;
    for (const Vec3& v : local) {
      s->vertices.push_back(X_body_geometry.Apply(v));
    }
  }
  for (LinkSurface& s : out.links) {
    FinishSurface(&s);
  }
  for (std::size_t f = 0; f < model.frames().size(); ++f) {
    if (touched[f] == 0) {
      out.without_geometry.push_back(model.frames()[f].name);
    }
  }
  return out;
}

}  // namespace wbe::core
