// Collision geometry: the binary STL reader, convex hulls of the icub-models meshes, fallbacks
// when a mesh is missing, and standing on the hulls.

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "sim_test_util.hpp"
#include "wbe/sim/meshes.hpp"
#include "wbe/sim/plant.hpp"
#include "wbe/sim/simulation.hpp"

namespace wbe::sim {
namespace {

using test::Icub;
using test::Near;
namespace fs = std::filesystem;

fs::path TempDir() {
  const fs::path dir = fs::temp_directory_path() / ("wbe_colliders_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

/// Writes a binary STL with the given triangles (9 floats each); `count` overrides the header.
void WriteStl(const fs::path& file, const std::vector<std::array<float, 9>>& triangles,
              std::int64_t count = -1, std::size_t drop_bytes = 0) {
  std::string bytes(80, ' ');
  const auto n = static_cast<std::uint32_t>(count < 0 ? triangles.size() : count);
  bytes.append(reinterpret_cast<const char*>(&n), 4);
  for (const auto& t : triangles) {
    const float normal[3] = {0.0F, 0.0F, 1.0F};
    bytes.append(reinterpret_cast<const char*>(normal), 12);
    bytes.append(reinterpret_cast<const char*>(t.data()), 36);
    bytes.append(2, '\0');
  }
  bytes.resize(bytes.size() - drop_bytes);
  std::ofstream(file, std::ios::binary) << bytes;
}

std::string StlError(const fs::path& file) {
  try {
    (void)ReadBinaryStl(file);
  } catch (const MeshError& e) {
    return e.what();
  }
  return "no error";
}

TEST(Stl, ReadsTheTrianglesAndTheirBoundingBox) {
  const fs::path file = TempDir() / "two.stl";
  WriteStl(file, {{0, 0, 0, 1, 0, 0, 0, 2, 0}, {0, 0, -3, 1, 0.5F, 0.25F, -1, 0, 0}});
  const StlMesh mesh = ReadBinaryStl(file);
  EXPECT_EQ(mesh.triangles, 2);
  ASSERT_EQ(mesh.vertices.size(), 6U);
  EXPECT_TRUE(Near(mesh.vertices[4], Vec3(1.0, 0.5, 0.25), 0.0));
  EXPECT_TRUE(Near(mesh.min, Vec3(-1.0, 0.0, -3.0), 0.0));
  EXPECT_TRUE(Near(mesh.max, Vec3(1.0, 2.0, 0.25), 0.0));
}

TEST(Stl, BadFilesGiveErrorsNamingTheFile) {
  const fs::path dir = TempDir();
  const std::vector<std::array<float, 9>> one = {{0, 0, 0, 1, 0, 0, 0, 1, 0}};

  const fs::path truncated = dir / "truncated.stl";
  WriteStl(truncated, one, -1, 7);
  std::string e = StlError(truncated);
  EXPECT_NE(e.find(truncated.string()), std::string::npos) << e;
  EXPECT_NE(e.find("declares 1 triangles, which take 134 bytes, but the file has 127"),
            std::string::npos)
      << e;

  const fs::path overcounted = dir / "overcounted.stl";
  WriteStl(overcounted, one, 1000);
  e = StlError(overcounted);
  EXPECT_NE(e.find("declares 1000 triangles"), std::string::npos) << e;

  const fs::path tiny = dir / "tiny.stl";
  std::ofstream(tiny, std::ios::binary) << "solid";
  e = StlError(tiny);
  EXPECT_NE(e.find(tiny.string() + ": not a binary STL: 5 bytes"), std::string::npos) << e;

  const fs::path ascii = dir / "ascii.stl";
  std::ofstream(ascii, std::ios::binary)
      << "solid cube\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n"
      << "   vertex 0 1 0\n  endloop\n endfacet\nendsolid cube\n";
  e = StlError(ascii);
  EXPECT_NE(e.find(ascii.string() + ": an ASCII STL"), std::string::npos) << e;

  const fs::path nan = dir / "nan.stl";
  const float q = std::numeric_limits<float>::quiet_NaN();
  WriteStl(nan, {one[0], {0, 0, 0, 1, q, 0, 0, 1, 0}});
  e = StlError(nan);
  EXPECT_NE(e.find(nan.string() + ": triangle 1 (of 2), vertex 1 is not finite"), std::string::npos)
      << e;

  const fs::path empty = dir / "empty.stl";
  WriteStl(empty, {});
  EXPECT_NE(StlError(empty).find("has no triangle"), std::string::npos);

  e = StlError(dir / "absent.stl");
  EXPECT_NE(e.find((dir / "absent.stl").string() + ": cannot open"), std::string::npos) << e;
}

TEST(Stl, ReducedHullKeepsTheBoundingBoxAndOnlyInputPoints) {
  // Points on a sphere plus interior points: the interior ones must never be chosen.
  std::vector<Vec3> points;
  for (int i = 0; i < 2000; ++i) {
    const double z = -1.0 + 2.0 * (i + 0.5) / 2000.0;
    const double a = 2.399963229728653 * i;
    const double r = std::sqrt(1.0 - z * z);
    points.emplace_back(3.0 * r * std::cos(a), 2.0 * r * std::sin(a), z);
    points.emplace_back(0.5 * r * std::cos(a), 0.5 * r * std::sin(a), 0.5 * z);  // interior
  }
  const std::vector<Vec3> hull = ReducedHullPoints(points, 64);
  ASSERT_GE(hull.size(), 6U);
  ASSERT_LE(hull.size(), 64U);
  Vec3 lo = Vec3::Constant(1e9), hi = Vec3::Constant(-1e9);
  Vec3 plo = lo, phi = hi;
  for (const Vec3& p : points) {
    plo = plo.cwiseMin(p);
    phi = phi.cwiseMax(p);
  }
  for (const Vec3& h : hull) {
    lo = lo.cwiseMin(h);
    hi = hi.cwiseMax(h);
    // on the outer ellipsoid (x/3)^2 + (y/2)^2 + z^2 = 1
    EXPECT_NEAR(std::pow(h.x() / 3.0, 2) + std::pow(h.y() / 2.0, 2) + h.z() * h.z(), 1.0, 1e-9);
  }
  EXPECT_TRUE(Near(lo, plo, 0.0));
  EXPECT_TRUE(Near(hi, phi, 0.0));
}

/// The bounding box of a binary STL read here byte by byte (independently of ReadBinaryStl).
std::pair<Vec3, Vec3> StlBounds(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::uint32_t n = 0;
  std::memcpy(&n, bytes.data() + 80, 4);
  Vec3 lo = Vec3::Constant(1e30), hi = Vec3::Constant(-1e30);
  for (std::uint32_t t = 0; t < n; ++t) {
    for (int v = 0; v < 3; ++v) {
      float x[3];
      std::memcpy(x, bytes.data() + 84 + 50 * t + 12 + 12 * v, 12);
      const Vec3 p(x[0], x[1], x[2]);
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  }
  return {lo, hi};
}

TEST(Colliders, EveryIcubMeshBecomesAHullSpanningItsScaledBoundingBox) {
  PlantOptions options;
  const Plant plant(Icub(), options);
  EXPECT_TRUE(plant.warnings().empty()) << plant.warnings().front();
  int hulls = 0;
  std::vector<bool> body_has_hull(Icub().nbodies(), false);
  for (const LinkCollider& c : plant.colliders()) {
    ASSERT_EQ(c.kind, LinkCollider::Kind::kMeshHull) << c.link;
    ++hulls;
    body_has_hull[c.body] = true;
    ASSERT_TRUE(fs::is_regular_file(c.mesh)) << c.mesh;
    EXPECT_NE(c.mesh.string().find("meshes/simmechanics"), std::string::npos) << c.mesh;
    const auto [lo, hi] = StlBounds(c.mesh);
    Vec3 hlo = Vec3::Constant(1e30), hhi = Vec3::Constant(-1e30);
    for (const Vec3& p : c.hull_points) {
      hlo = hlo.cwiseMin(p);
      hhi = hhi.cwiseMax(p);
    }
    // iCub's <mesh scale="0.001 0.001 0.001">: mm to m. Exact: the same product of a float.
    EXPECT_TRUE(Near(hlo, Vec3(0.001 * lo), 1e-15)) << c.link;
    EXPECT_TRUE(Near(hhi, Vec3(0.001 * hi), 1e-15)) << c.link;
    EXPECT_GE(c.hull_points.size(), 4U) << c.link;
    EXPECT_LE(c.hull_points.size(), static_cast<std::size_t>(options.hull_directions)) << c.link;
  }
  // iCubGenova04 has 39 links with a <collision> mesh (all binary STL, all shipped).
  EXPECT_EQ(hulls, 39);
  for (const char* link : {"root_link", "l_foot", "r_foot", "l_hand", "head", "chest"}) {
    EXPECT_TRUE(body_has_hull[Icub().frames()[Icub().FrameIndexOf(link)].body]) << link;
  }
}

TEST(Colliders, MissingOrBrokenMeshesFallBackToInertiaBoxesWithWarnings) {
  const fs::path dir = TempDir() / "urdf";
  fs::create_directories(dir / "meshes");
  // A good mesh (relative URI, scaled), a missing one (package://), a truncated one.
  WriteStl(dir / "meshes" / "good.stl", {{0, 0, 0, 10, 0, 0, 0, 20, 30}});
  WriteStl(dir / "meshes" / "broken.stl", {{0, 0, 0, 1, 0, 0, 0, 1, 0}}, -1, 3);
  // The fallback box: a uniform 0.1 x 0.2 x 0.3 m box of 2 kg has these moments.
  const double m = 2.0;
  const double ixx = m * (0.2 * 0.2 + 0.3 * 0.3) / 12.0;
  const double iyy = m * (0.1 * 0.1 + 0.3 * 0.3) / 12.0;
  const double izz = m * (0.1 * 0.1 + 0.2 * 0.2) / 12.0;
  auto num = [](double x) {
    std::ostringstream out;
    out.precision(17);
    out << x;
    return out.str();
  };
  auto link = [&](const std::string& name, const std::string& mesh) {
    return "<link name='" + name + "'><inertial><mass value='2'/><origin xyz='0.01 0 0'/>" +
           "<inertia ixx='" + num(ixx) + "' iyy='" + num(iyy) + "' izz='" + num(izz) +
           "' ixy='0' ixz='0' iyz='0'/></inertial>" + "<collision><geometry><mesh filename='" +
           mesh + "' scale='0.01 0.02 0.03'/></geometry></collision></link>";
  };
  const std::string urdf =
      "<robot name='meshy'>" + link("base", "meshes/good.stl") +
      link("arm", "package://no_such_package/meshes/arm.stl") +
      link("hand", "package://urdf/meshes/broken.stl") +
      "<joint name='j1' type='revolute'><parent link='base'/><child link='arm'/>"
      "<axis xyz='0 0 1'/><limit lower='-1' upper='1' effort='1' velocity='1'/></joint>"
      "<joint name='j2' type='revolute'><parent link='arm'/><child link='hand'/>"
      "<origin xyz='0.2 0 0'/><axis xyz='0 0 1'/>"
      "<limit lower='-1' upper='1' effort='1' velocity='1'/></joint></robot>";
  std::ofstream(dir / "model.urdf") << urdf;
  const core::Model model = core::Model::FromUrdfFile(dir / "model.urdf");
  const Plant plant(model, PlantOptions{});

  ASSERT_EQ(plant.colliders().size(), 3U);
  ASSERT_EQ(plant.warnings().size(), 2U);
  for (const LinkCollider& c : plant.colliders()) {
    if (c.link == "base") {
      ASSERT_EQ(c.kind, LinkCollider::Kind::kMeshHull);
      EXPECT_EQ(c.mesh, dir / "meshes" / "good.stl");
      std::vector<Vec3> expected = {Vec3(0, 0, 0), Vec3(0.1, 0, 0), Vec3(0, 0.4, 0.9)};
      ASSERT_EQ(c.hull_points.size(), 3U);
      for (std::size_t i = 0; i < 3; ++i) {
        EXPECT_TRUE(Near(c.hull_points[i], expected[i], 1e-15));
      }
      continue;
    }
    EXPECT_EQ(c.kind, LinkCollider::Kind::kFallbackBox) << c.link;
    std::vector<double> size(c.box_size.data(), c.box_size.data() + 3);
    std::sort(size.begin(), size.end());
    EXPECT_NEAR(size[0], 0.1, 1e-12) << c.link;
    EXPECT_NEAR(size[1], 0.2, 1e-12) << c.link;
    EXPECT_NEAR(size[2], 0.3, 1e-12) << c.link;
    // centred on the link's COM
    const core::Frame& f = model.frames()[model.FrameIndexOf(c.link)];
    EXPECT_TRUE(Near(c.X_body_shape.p, f.X_body_frame.Apply(Vec3(0.01, 0, 0)), 1e-12));
  }
  const std::string& missing = plant.warnings()[0].find("'arm'") != std::string::npos
                                   ? plant.warnings()[0]
                                   : plant.warnings()[1];
  const std::string& broken =
      &missing == &plant.warnings()[0] ? plant.warnings()[1] : plant.warnings()[0];
  EXPECT_NE(missing.find("link 'arm'"), std::string::npos) << missing;
  EXPECT_NE(missing.find("package://no_such_package/meshes/arm.stl"), std::string::npos) << missing;
  EXPECT_NE(missing.find("not found"), std::string::npos) << missing;
  EXPECT_NE(missing.find("using a box with the link's inertia"), std::string::npos) << missing;
  EXPECT_NE(broken.find("link 'hand'"), std::string::npos) << broken;
  EXPECT_NE(broken.find((dir / "meshes" / "broken.stl").string()), std::string::npos) << broken;
  EXPECT_NE(broken.find("not a valid binary STL"), std::string::npos) << broken;
}

TEST(Colliders, StandingOnTheMeshHullsStandsStill) {
  Scenario s = LoadScenario(test::SourcePath("config/scenarios/standing.yaml"));
  ASSERT_TRUE(s.link_colliders);
  ASSERT_TRUE(s.boxes.empty()) << "the shipped standing scenario stands on the hulls";
  s.duration = 1.5;
  static const ActuatorConfig actuators =
      LoadActuatorConfig(test::SourcePath("config/actuators.yaml"), Icub());
  Simulation simulation(Icub(), s, &actuators);
  EXPECT_TRUE(simulation.plant().warnings().empty());
  const core::Model& model = Icub();
  const Transform X0 = simulation.truth().X_world_base;
  const FrameIndex sole[2] = {model.FrameIndexOf("l_sole"), model.FrameIndexOf("r_sole")};
  const Vec3 sole0[2] = {simulation.plant().FramePoseWorld(sole[0]).p,
                         simulation.plant().FramePoseWorld(sole[1]).p};
  while (!simulation.done()) {
    ASSERT_EQ(simulation.Step(), core::Status::kOk);
  }
  const PlantTruth& truth = simulation.truth();
  // Only the feet touch the ground, and they carry the weight.
  double fz = 0.0;
  for (BodyIndex b = 0; b < model.nbodies(); ++b) {
    if (!truth.in_contact[b]) {
      continue;
    }
    const auto& links = model.bodies()[b].links;
    const bool foot = std::find(links.begin(), links.end(), "l_foot") != links.end() ||
                      std::find(links.begin(), links.end(), "r_foot") != links.end();
    EXPECT_TRUE(foot) << "body '" << model.bodies()[b].name << "' touches the ground";
    const Transform X =
        simulation.plant().FramePoseWorld(model.FrameIndexOf(model.bodies()[b].name));
    fz += (X.R * truth.contact_wrench[b].head<3>()).z();
  }
  const double weight = model.total_mass() * 9.81;
  EXPECT_NEAR(fz, weight, 0.01 * weight);
  EXPECT_GE(truth.contact_points, 4);
  // Still: the feet have not slipped, the robot has not fallen nor turned (the upper body
  // sways ~1 cm on its elastic joints under the PD, settling slowly).
  EXPECT_LT((truth.X_world_base.p - X0.p).norm(), 0.02);
  EXPECT_LT(Eigen::AngleAxisd(X0.R.transpose() * truth.X_world_base.R).angle(), 0.03);
  for (int k = 0; k < 2; ++k) {
    EXPECT_LT((simulation.plant().FramePoseWorld(sole[k]).p - sole0[k]).head<2>().norm(), 5e-4)
        << "sole " << k << " slipped";
  }
  // The feet rest flat on the ground: the lowest hull point is on it (to the rigid contact's
  // residual penetration) and both soles are level, at the meshes' 10.5 mm below their frames.
  EXPECT_NEAR(simulation.plant().LowestColliderHeight(), 0.0, 1e-4);
  for (int k = 0; k < 2; ++k) {
    const Transform X = simulation.plant().FramePoseWorld(sole[k]);
    EXPECT_NEAR(X.p.z(), 0.0105, 2e-4) << "sole " << k;
    EXPECT_GT(X.R(2, 2), std::cos(0.005)) << "sole " << k << " tilts";
  }
}

}  // namespace
}  // namespace wbe::sim
