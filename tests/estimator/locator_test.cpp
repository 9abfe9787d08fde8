// The contact locator (core/src/locator.cpp, link_surfaces.cpp): closed-form intersections
// with a box, a cylinder and a scaled STL mesh of a small URDF; the statuses and the rule;
// bad input (missing and unreadable meshes, links without geometry); and the iCub forearm with
// a synthetic residual through the Estimator, against RNEA truth.

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "estimator_test_util.hpp"
#include "wbe/core/locator.hpp"
#include "wbe/core/mesh.hpp"

namespace wbe::core::test {
namespace {

namespace fs = std::filesystem;

fs::path TempDir() {
  const fs::path dir = fs::temp_directory_path() / ("wbe_locator_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

/// A binary STL of an axis-aligned cube of edge `edge` centred at the origin (file units),
/// wound outward.
void WriteCubeStl(const fs::path& file, float edge) {
  const float h = edge / 2;
  // 8 corners, 12 triangles, counter-clockwise from outside.
  const float c[8][3] = {{-h, -h, -h}, {h, -h, -h}, {h, h, -h}, {-h, h, -h},
                         {-h, -h, h},  {h, -h, h},  {h, h, h},  {-h, h, h}};
  const int tris[12][3] = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                           {2, 3, 7}, {2, 7, 6}, {1, 2, 6}, {1, 6, 5}, {0, 4, 7}, {0, 7, 3}};
  std::string bytes(80, ' ');
  const std::uint32_t n = 12;
  bytes.append(reinterpret_cast<const char*>(&n), 4);
  for (const auto& t : tris) {
    const float normal[3] = {0, 0, 0};
    bytes.append(reinterpret_cast<const char*>(normal), 12);
    for (int v : t) {
      bytes.append(reinterpret_cast<const char*>(c[v]), 12);
    }
    bytes.append(2, '\0');
  }
  std::ofstream(file, std::ios::binary) << bytes;
}

constexpr const char* kInertial =
    "<inertial><mass value=\"1.0\"/><inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.01\" "
    "iyz=\"0\" izz=\"0.01\"/></inertial>";

/// A two-link arm: `base` with a box (offset origin), `arm` with a cylinder, `tool` (fixed to
/// arm) with a cube mesh in mm scaled by 0.001, and `tag` with no collision.
std::string ArmUrdf(const std::string& mesh_uri) {
  std::string x = "<?xml version=\"1.0\"?><robot name=\"arm\">";
  x += std::string("<link name=\"base\">") + kInertial +
       "<collision><origin xyz=\"0 0 -0.1\" rpy=\"0 0 0\"/><geometry><box size=\"0.2 0.4 "
       "0.2\"/></geometry></collision></link>";
  x += std::string("<link name=\"arm\">") + kInertial +
       "<collision><origin xyz=\"0 0 0.25\" rpy=\"0 0 0\"/><geometry><cylinder radius=\"0.05\" "
       "length=\"0.5\"/></geometry></collision></link>";
  x += std::string("<link name=\"tool\">") + kInertial +
       "<collision><origin xyz=\"0 0 0\" rpy=\"0 0 1.5707963267948966\"/><geometry><mesh "
       "filename=\"" +
       mesh_uri + "\" scale=\"0.001 0.001 0.001\"/></geometry></collision></link>";
  x += "<link name=\"tag\"/>";
  x += "<joint name=\"shoulder\" type=\"revolute\"><parent link=\"base\"/><child link=\"arm\"/>"
       "<origin xyz=\"0 0 0.1\" rpy=\"0 0 0\"/><axis xyz=\"0 1 0\"/>"
       "<limit lower=\"-2\" upper=\"2\" effort=\"10\" velocity=\"1\"/></joint>";
  x += "<joint name=\"tool_joint\" type=\"fixed\"><parent link=\"arm\"/><child link=\"tool\"/>"
       "<origin xyz=\"0 0 0.6\" rpy=\"0 0 0\"/></joint>";
  x += "<joint name=\"tag_joint\" type=\"fixed\"><parent link=\"arm\"/><child link=\"tag\"/>"
       "<origin xyz=\"0 0 0.3\" rpy=\"0 0 0\"/></joint>";
  return x + "</robot>";
}

struct Arm {
  fs::path dir;
  fs::path urdf;
  std::unique_ptr<Model> model;
};

Arm MakeArm(const std::string& tag, const std::string& mesh_uri = "cube.stl",
            bool write_mesh = true) {
  Arm a;
  a.dir = TempDir() / tag;
  fs::create_directories(a.dir);
  if (write_mesh) {
    WriteCubeStl(a.dir / "cube.stl", 100.0F);  // 100 mm -> 0.1 m
  }
  a.urdf = a.dir / "arm.urdf";
  std::ofstream(a.urdf) << ArmUrdf(mesh_uri);
  a.model = std::make_unique<Model>(Model::FromUrdfFile(a.urdf));
  return a;
}

std::string MeshErrorOf(const Model& model, const fs::path& urdf) {
  try {
    (void)LoadLinkSurfaces(model, urdf);
  } catch (const MeshError& e) {
    return e.what();
  }
  return "no error";
}

const LinkSurface& SurfaceOf(const LinkSurfaces& s, const Model& m, const std::string& link) {
  const int i = s.surface_of_frame[static_cast<std::size_t>(m.FrameIndexOf(link))];
  EXPECT_GE(i, 0) << link;
  return s.links[static_cast<std::size_t>(i)];
}

/// FirstEntry with the line given in the surface's link frame (a body frame has the joint
/// axis as z, so it may be rotated from the link frame).
bool EntryInLink(const LinkSurface& s, const Vec3& p_link, const Vec3& d_link, double* t) {
  return FirstEntry(s, s.X_body_link.Apply(p_link), s.X_body_link.R * d_link, t);
}

TEST(LinkSurfaces, BoxCylinderAndScaledMeshInBodyFrames) {
  const Arm arm = MakeArm("shapes");
  const LinkSurfaces s = LoadLinkSurfaces(*arm.model, arm.urdf);
  ASSERT_EQ(s.links.size(), 3U);
  EXPECT_EQ(s.without_geometry, std::vector<std::string>{"tag"});
  // Box: 0.2 x 0.4 x 0.2 centred at z = -0.1 in base. A line along -x at (y, z) = (0.1, -0.05)
  // enters at x = +0.1: with p0 = (1, 0.1, -0.05), t = 0.9.
  double t = 0.0;
  const LinkSurface& box = SurfaceOf(s, *arm.model, "base");
  ASSERT_TRUE(EntryInLink(box, Vec3(1.0, 0.1, -0.05), -Vec3::UnitX(), &t));
  EXPECT_NEAR(t, 0.9, 1e-12);
  // From the other side, and along +z from below: enters at z = -0.2.
  ASSERT_TRUE(EntryInLink(box, Vec3(-1.0, 0.1, -0.05), Vec3::UnitX(), &t));
  EXPECT_NEAR(t, 0.9, 1e-12);
  ASSERT_TRUE(EntryInLink(box, Vec3(0.05, 0.15, 0.0), Vec3::UnitZ(), &t));
  EXPECT_NEAR(t, -0.2, 1e-12);
  EXPECT_FALSE(EntryInLink(box, Vec3(0.0, 0.3, 0.0), Vec3::UnitX(), &t));  // passes beside it
  // Cylinder r = 0.05 along the arm's z over [0, 0.5], in the arm's link frame: a line along -x
  // at y = 0.03 enters at x = sqrt(r^2 - y^2) = 0.04 (the 32-gon: within r (1 - cos(pi/32))).
  const LinkSurface& cyl = SurfaceOf(s, *arm.model, "arm");
  ASSERT_TRUE(EntryInLink(cyl, Vec3(1.0, 0.03, 0.2), -Vec3::UnitX(), &t));
  // (the chord's error along x is the radial one over cos(asin(0.6)) = 0.8)
  EXPECT_NEAR(1.0 - t, 0.04, 0.05 * (1.0 - std::cos(M_PI / 32)) / 0.8 + 1e-12);
  // The top cap (z = 0.5), from above.
  ASSERT_TRUE(EntryInLink(cyl, Vec3(0.01, 0.01, 1.0), -Vec3::UnitZ(), &t));
  EXPECT_NEAR(t, 0.5, 1e-12);
  // The tool's cube: 0.1 m (scaled from mm), at its link's origin (tool is merged into arm's
  // body), rotated about z: still the same cube. Entry along -z from above at z = 0.05.
  const LinkSurface& tool = SurfaceOf(s, *arm.model, "tool");
  EXPECT_EQ(tool.body, cyl.body);
  ASSERT_EQ(tool.files.size(), 1U);
  ASSERT_TRUE(EntryInLink(tool, Vec3(0.02, -0.03, 1.0), -Vec3::UnitZ(), &t));
  EXPECT_NEAR(t, 0.95, 1e-6);  // floats in the file
  ASSERT_TRUE(EntryInLink(tool, Vec3(0.02, 1.0, 0.01), -Vec3::UnitY(), &t));
  EXPECT_NEAR(t, 0.95, 1e-6);
}

TEST(LinkSurfaces, MissingOrUnreadableMeshNamesLinkAndFile) {
  const Arm missing = MakeArm("missing", "nowhere/cube.stl", false);
  const std::string e1 = MeshErrorOf(*missing.model, missing.urdf);
  EXPECT_NE(e1.find("link 'tool'"), std::string::npos) << e1;
  EXPECT_NE(e1.find("nowhere/cube.stl"), std::string::npos) << e1;
  EXPECT_NE(e1.find("arm.urdf"), std::string::npos) << e1;

  const Arm garbage = MakeArm("garbage", "cube.stl", false);
  std::ofstream(garbage.dir / "cube.stl")
      << "solid cube\n  facet normal 0 0 1\n    outer loop\n      vertex 0 0 0\n      vertex 1 0 0\n"
         "      vertex 0 1 0\n    endloop\n  endfacet\nendsolid cube\n";
  const std::string e2 = MeshErrorOf(*garbage.model, garbage.urdf);
  EXPECT_NE(e2.find("link 'tool'"), std::string::npos) << e2;
  EXPECT_NE(e2.find((garbage.dir / "cube.stl").string()), std::string::npos) << e2;
  EXPECT_NE(e2.find("ASCII"), std::string::npos) << e2;
}

/// The residual of a pure force f (base coordinates) at point p (base coordinates), about the
/// base origin.
Vec6 ForceAt(const Vec3& p, const Vec3& f) {
  Vec6 w;
  w << f, p.cross(f);
  return w;
}

TEST(ContactLocator, StatusesAndTheRule) {
  const Arm arm = MakeArm("rule");
  const Model& model = *arm.model;
  LocalisationOptions options;
  options.surfaces = std::make_shared<const LinkSurfaces>(LoadLinkSurfaces(model, arm.urdf));
  options.sub_models = {model.submodels()[0].name};
  options.min_force = 1.0;
  options.consistency_tolerance = 0.01;
  ContactLocator locator(model, options);
  Data data(model);
  VecX q = VecX::Zero(model.nq());
  q[0] = 0.4;  // the arm tilted about y
  ASSERT_EQ(ForwardKinematics(model, &data, q), Status::kOk);
  const Transform X_arm = FramePose(model, data, model.FrameIndexOf("arm"));  // link frame
  LocatedContact out;

  // A push on the cylinder's side, along the arm's -x at height 0.2: located on `arm`.
  const Vec3 p_arm(0.05, 0.0, 0.2);
  const Vec3 f = X_arm.R * Vec3(-8.0, 0.0, 0.0);
  locator.Locate(0, data, ForceAt(X_arm.Apply(p_arm), f), 0.0, &out);
  ASSERT_EQ(out.status, LocationStatus::kLocated);
  EXPECT_EQ(out.link, model.FrameIndexOf("arm"));
  EXPECT_LT((out.point - p_arm).norm(), 1e-9);
  EXPECT_LT((out.force - Vec3(-8.0, 0.0, 0.0)).norm(), 1e-9);
  EXPECT_LT((out.point_base - X_arm.Apply(p_arm)).norm(), 1e-9);
  EXPECT_EQ(out.candidate_count, 1);

  // Below the minimum force: none. A moment about the line: not a point.
  locator.Locate(0, data, ForceAt(X_arm.Apply(p_arm), 0.5 * f.normalized()), 0.0, &out);
  EXPECT_EQ(out.status, LocationStatus::kNoForce);
  Vec6 twisted = ForceAt(X_arm.Apply(p_arm), f);
  twisted.tail<3>() += 0.05 * f.normalized();
  locator.Locate(0, data, twisted, 0.0, &out);
  EXPECT_EQ(out.status, LocationStatus::kNotPoint);
  EXPECT_NEAR(out.moment_error, 0.05, 1e-12);
  // A line that misses every surface: not a point.
  locator.Locate(0, data, ForceAt(X_arm.Apply(Vec3(0.5, 0.5, 0.2)), f), 0.0, &out);
  EXPECT_EQ(out.status, LocationStatus::kNotPoint);

  // A push down the arm's axis from above: the line enters the tool's cube (top, z = 0.65),
  // the cylinder's top cap (z = 0.5) and the base's box. Ambiguous; all head-on, so the first
  // entry (the tool) is chosen when no recent point is remembered...
  const Vec3 down = X_arm.R * Vec3(0.0, 0.0, -10.0);
  const Vec3 on_top = X_arm.Apply(Vec3(0.01, 0.01, 0.65));
  locator.Reset();
  locator.Locate(0, data, ForceAt(on_top, down), 1.0, &out);
  ASSERT_EQ(out.status, LocationStatus::kAmbiguous);
  ASSERT_EQ(out.candidate_count, 3);
  EXPECT_EQ(out.candidates[0], model.FrameIndexOf("tool"));
  EXPECT_EQ(out.candidates[1], model.FrameIndexOf("arm"));
  EXPECT_EQ(out.candidates[2], model.FrameIndexOf("base"));
  EXPECT_NEAR(out.point_base.dot(X_arm.R.col(2)) - X_arm.p.dot(X_arm.R.col(2)), 0.65, 1e-6);
  // ...and the candidate nearest the last located point when one is recent: first a located
  // push at the cylinder's top edge region, then the ambiguous one.
  locator.Locate(0, data, ForceAt(X_arm.Apply(Vec3(0.05, 0.01, 0.49)), f), 2.0, &out);
  ASSERT_EQ(out.status, LocationStatus::kLocated);
  locator.Locate(0, data, ForceAt(on_top, down), 2.1, &out);
  ASSERT_EQ(out.status, LocationStatus::kAmbiguous);
  EXPECT_EQ(out.candidates[0], model.FrameIndexOf("arm"));
  EXPECT_NEAR(out.point.z(), 0.5, 1e-9);
  // Past the memory, the first entry again.
  locator.Locate(0, data, ForceAt(on_top, down), 3.0, &out);
  EXPECT_EQ(out.candidates[0], model.FrameIndexOf("tool"));
}

/// 12 triangles of an axis-aligned box (centre c, half-extents h), wound outward.
std::vector<Vec3> BoxTriangles(const Vec3& c, const Vec3& h) {
  std::vector<Vec3> v;
  for (int axis = 0; axis < 3; ++axis) {
    for (double side : {-1.0, 1.0}) {
      const Vec3 n = side * Vec3::Unit(axis);
      const Vec3 a = Vec3::Unit((axis + 1) % 3).cwiseProduct(h);
      const Vec3 b = Vec3::Unit((axis + 2) % 3).cwiseProduct(h);
      const Vec3 o = c + n.cwiseProduct(h);
      // Counter-clockwise seen from outside: (a x b) is along +axis.
      const Vec3 p00 = o - a - b, p10 = o + a - b, p11 = o + a + b, p01 = o - a + b;
      if (side > 0) {
        v.insert(v.end(), {p00, p10, p11, p00, p11, p01});
      } else {
        v.insert(v.end(), {p00, p11, p10, p00, p01, p11});
      }
    }
  }
  return v;
}

// One link the line enters twice, and an entry outside the friction cone before a good one:
// every entry inside the cone is a candidate point (the old first-entry-per-link rule dropped a
// link whose first entry was oblique, and called a twice-entered link "located").
TEST(ContactLocator, EveryEntryInsideTheConeCounts) {
  const Arm arm = MakeArm("entries");
  const Model& model = *arm.model;
  Data data(model);
  ASSERT_EQ(ForwardKinematics(model, &data, VecX::Zero(model.nq())), Status::kOk);
  const Transform X_tag = FramePose(model, data, model.FrameIndexOf("tag"));
  // In the tag frame: box B at x in [-0.3, -0.2], a plate at x = 0.2 whose normal is 60 deg
  // from +x (outside the 45 deg cone of a force along -x), and (second surface) box C at x in
  // [0.4, 0.5]; all at y = 0.2, clear of the arm's cylinder.
  std::vector<Vec3> with_b = BoxTriangles(Vec3(-0.25, 0.2, 0.0), Vec3(0.05, 0.05, 0.05));
  const Vec3 np(std::cos(M_PI / 3), std::sin(M_PI / 3), 0.0);
  const Vec3 u = Vec3::UnitZ().cross(np) * 0.05;
  const Vec3 w = Vec3::UnitZ() * 0.05;
  const Vec3 pc(0.2, 0.2, 0.0);
  const std::array<Vec3, 6> plate = {Vec3(pc - u - w), Vec3(pc + u - w), Vec3(pc + u + w),
                                      Vec3(pc - u - w), Vec3(pc + u + w), Vec3(pc - u + w)};
  with_b.insert(with_b.end(), plate.begin(), plate.end());  // (u x w) is along np
  std::vector<Vec3> with_c = with_b;
  for (const Vec3& q : BoxTriangles(Vec3(0.45, 0.2, 0.0), Vec3(0.05, 0.05, 0.05))) {
    with_c.push_back(q);
  }
  auto locator_with = [&](std::vector<Vec3> tris) {
    LinkSurfaces s = LoadLinkSurfaces(model, arm.urdf);
    AddLinkSurface(model, "tag", std::move(tris), &s);
    LocalisationOptions options;
    options.surfaces = std::make_shared<const LinkSurfaces>(std::move(s));
    options.sub_models = {model.submodels()[0].name};
    return ContactLocator(model, options);
  };
  const Vec3 f = X_tag.R * Vec3(-10.0, 0.0, 0.0);
  const Vec6 residual = ForceAt(X_tag.Apply(Vec3(-0.2, 0.2, 0.01)), f);
  const FrameIndex tag = model.FrameIndexOf("tag");
  LocatedContact out;
  {
    ContactLocator locator = locator_with(with_b);
    locator.Locate(0, data, residual, 0.0, &out);
    ASSERT_EQ(out.status, LocationStatus::kLocated);  // the plate's oblique entry is skipped
    EXPECT_EQ(out.link, tag);
    EXPECT_EQ(out.entry_count, 1);
    EXPECT_LT((out.point - Vec3(-0.2, 0.2, 0.01)).norm(), 1e-9);
  }
  {
    ContactLocator locator = locator_with(with_c);
    locator.Locate(0, data, residual, 0.0, &out);
    ASSERT_EQ(out.status, LocationStatus::kAmbiguous);  // C's face and B's face: one link
    EXPECT_EQ(out.candidate_count, 1);
    EXPECT_EQ(out.candidates[0], tag);
    EXPECT_EQ(out.entry_count, 2);
    EXPECT_LT((out.point - Vec3(0.5, 0.2, 0.01)).norm(), 1e-9);  // both head-on: the first
    // A contact that stays put near B (memory) picks B's entry...
    const Vec3 near_b = X_tag.Apply(Vec3(-0.21, 0.22, 0.01));
    locator.Locate(0, data, ForceAt(near_b, X_tag.R * Vec3(0, -9, 0)), 1.0, &out);
    ASSERT_EQ(out.status, LocationStatus::kLocated);
    locator.Locate(0, data, residual, 1.1, &out);
    EXPECT_LT((out.point - Vec3(-0.2, 0.2, 0.01)).norm(), 1e-9);
    // ...but once released (below min_force) the next contact is new: the first entry again.
    locator.Locate(0, data, Vec6::Zero(), 1.2, &out);
    EXPECT_EQ(out.status, LocationStatus::kNoForce);
    locator.Locate(0, data, residual, 1.3, &out);
    EXPECT_LT((out.point - Vec3(0.5, 0.2, 0.01)).norm(), 1e-9);
  }
}

// A hollow link (a box with a box-shaped cavity, as the iCub's upper-arm and thigh shells): a
// push through its near wall has a second entry on the cavity's far side, which nothing can
// reach along the line. Hidden when the line behind it crosses a surface within `reach` (the
// near wall, across the cavity), and kept when the cavity is wider than that, or reach is 0.
TEST(ContactLocator, TheFarWallOfAHollowLinkIsHidden) {
  const Arm arm = MakeArm("hollow");
  const Model& model = *arm.model;
  Data data(model);
  ASSERT_EQ(ForwardKinematics(model, &data, VecX::Zero(model.nq())), Status::kOk);
  const Transform X_tag = FramePose(model, data, model.FrameIndexOf("tag"));
  const FrameIndex tag = model.FrameIndexOf("tag");
  // Outer half-extent 0.05 m at (0, 0.2, 0) in the tag frame, clear of the arm's cylinder; the
  // cavity's half-extent `inner`, its faces wound inward (normals into the cavity).
  auto shell = [](double inner) {
    std::vector<Vec3> tris = BoxTriangles(Vec3(0.0, 0.2, 0.0), Vec3(0.05, 0.05, 0.05));
    const std::vector<Vec3> cavity = BoxTriangles(Vec3(0.0, 0.2, 0.0), Vec3::Constant(inner));
    for (std::size_t i = 0; i < cavity.size(); i += 3) {
      tris.insert(tris.end(), {cavity[i], cavity[i + 2], cavity[i + 1]});
    }
    return tris;
  };
  auto locate = [&](double inner, double reach, LocatedContact* out) {
    LinkSurfaces s = LoadLinkSurfaces(model, arm.urdf);
    AddLinkSurface(model, "tag", shell(inner), &s);
    LocalisationOptions options;
    options.surfaces = std::make_shared<const LinkSurfaces>(std::move(s));
    options.sub_models = {model.submodels()[0].name};
    options.reach = reach;
    ContactLocator locator(model, options);
    // Along -x through the near wall (x = 0.05), the cavity and the far wall; the far wall's
    // inner face (x = -inner) is the line's second entry.
    locator.Locate(0, data, ForceAt(X_tag.Apply(Vec3(0.05, 0.21, 0.01)), X_tag.R * Vec3(-10, 0, 0)),
                   0.0, out);
  };
  LocatedContact out;
  // Cavity 4 cm across (walls 3 cm): the far entry is hidden by the near wall 4 cm behind it.
  locate(0.02, 0.05, &out);
  ASSERT_EQ(out.status, LocationStatus::kLocated);
  EXPECT_EQ(out.link, tag);
  EXPECT_EQ(out.entry_count, 1);
  EXPECT_EQ(out.hidden_count, 1);
  EXPECT_LT((out.point - Vec3(0.05, 0.21, 0.01)).norm(), 1e-9);
  // Without the rule, both entries of the one link: ambiguous.
  locate(0.02, 0.0, &out);
  ASSERT_EQ(out.status, LocationStatus::kAmbiguous);
  EXPECT_EQ(out.entry_count, 2);
  EXPECT_EQ(out.hidden_count, 0);
  EXPECT_EQ(out.candidate_count, 1);
  // Cavity 8 cm across, wider than reach: nothing within 5 cm behind the far entry.
  locate(0.04, 0.05, &out);
  ASSERT_EQ(out.status, LocationStatus::kAmbiguous);
  EXPECT_EQ(out.entry_count, 2);
  EXPECT_EQ(out.hidden_count, 0);
  // A longer reach covers it.
  locate(0.04, 0.1, &out);
  ASSERT_EQ(out.status, LocationStatus::kLocated);
  EXPECT_EQ(out.hidden_count, 1);
  EXPECT_LT((out.point - Vec3(0.05, 0.21, 0.01)).norm(), 1e-9);
}

// Smoothing: the line of a contact at rest is cast from the average of its residuals (pure
// forces through one point average to a pure force through it), so the noise averages out; a
// sample through another point starts again from itself; a release forgets; and the average
// follows the link when the robot moves.
TEST(ContactLocator, AContactAtRestIsAveragedAndANewOneStartsAgain) {
  const Arm arm = MakeArm("smoothing");
  const Model& model = *arm.model;
  const FrameIndex arm_link = model.FrameIndexOf("arm");
  auto locator_with = [&](double smoothing) {
    LocalisationOptions options;
    options.surfaces = std::make_shared<const LinkSurfaces>(LoadLinkSurfaces(model, arm.urdf));
    options.sub_models = {model.submodels()[0].name};
    ThresholdsFromNoise(0.05, 0.005, 0.6, &options);
    options.smoothing = smoothing;
    return ContactLocator(model, options);
  };
  Data data(model);
  VecX q = VecX::Zero(model.nq());
  q[0] = 0.4;
  ASSERT_EQ(ForwardKinematics(model, &data, q), Status::kOk);
  const Transform X_arm = FramePose(model, data, arm_link);
  const Vec3 p_arm(0.05, 0.0, 0.2);  // on the cylinder's side
  const Vec3 f = X_arm.R * Vec3(-6.0, 0.0, 1.0);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise_f(0.0, 0.05), noise_m(0.0, 0.005);
  std::vector<Vec6> samples;
  for (int k = 0; k < 200; ++k) {
    Vec6 w = ForceAt(X_arm.Apply(p_arm), f);
    // The sensor's noise seen at the base origin: its force noise acts at the sensor, 0.1 m
    // below the base origin here.
    const Vec3 df(noise_f(rng), noise_f(rng), noise_f(rng));
    w.head<3>() += df;
    w.tail<3>() += Vec3(0.0, 0.0, -0.1).cross(df) + Vec3(noise_m(rng), noise_m(rng), noise_m(rng));
    samples.push_back(w);
  }
  auto mean_error = [&](double smoothing, int* last_averaged) {
    ContactLocator locator = locator_with(smoothing);
    LocatedContact out;
    double sum = 0.0;
    int n = 0;
    for (int k = 0; k < 200; ++k) {
      locator.Locate(0, data, samples[static_cast<std::size_t>(k)], 0.001 * k, &out);
      EXPECT_EQ(out.status, LocationStatus::kLocated) << k;
      EXPECT_EQ(out.link, arm_link);
      if (k >= 50) {
        sum += (out.point - p_arm).norm();
        ++n;
      }
    }
    *last_averaged = out.averaged;
    return sum / n;
  };
  int averaged_off = 0;
  int averaged_on = 0;
  const double error_off = mean_error(0.0, &averaged_off);
  const double error_on = mean_error(0.02, &averaged_on);
  EXPECT_EQ(averaged_off, 1);
  EXPECT_EQ(averaged_on, 200);
  EXPECT_GT(error_off, 1e-3);             // per sample: millimetres at 6 N
  EXPECT_LT(error_on, error_off / 3.0);   // averaged over ~40 samples: several times less

  ContactLocator locator = locator_with(0.02);
  LocatedContact out;
  for (int k = 0; k < 30; ++k) {
    locator.Locate(0, data, samples[static_cast<std::size_t>(k)], 0.001 * k, &out);
  }
  EXPECT_EQ(out.averaged, 30);
  // Another point, 0.15 m higher on the cylinder: this sample alone, at the new point.
  const Vec3 p_high(0.05, 0.0, 0.35);
  locator.Locate(0, data, ForceAt(X_arm.Apply(p_high), f), 0.030, &out);
  ASSERT_EQ(out.status, LocationStatus::kLocated) << out.moment_error << " " << out.averaged;
  EXPECT_EQ(out.averaged, 1);
  EXPECT_LT((out.point - p_high).norm(), 1e-9);
  // A release forgets: the next sample starts again, even at the same point.
  locator.Locate(0, data, Vec6::Zero(), 0.031, &out);
  EXPECT_EQ(out.status, LocationStatus::kNoForce);
  locator.Locate(0, data, ForceAt(X_arm.Apply(p_high), f), 0.032, &out);
  EXPECT_EQ(out.averaged, 1);

  // The arm turns 0.3 rad in 100 samples with the contact fixed on it, and the force turns
  // with it: noise-free, every sample is located exactly (the average is carried in the
  // link's frame; a base-frame average would lag behind the turning line).
  ContactLocator moving = locator_with(0.02);
  for (int k = 0; k < 100; ++k) {
    q[0] = 0.4 + 0.003 * k;
    ASSERT_EQ(ForwardKinematics(model, &data, q), Status::kOk);
    const Transform X = FramePose(model, data, arm_link);
    const Vec3 f_k = X.R * Vec3(-6.0, 0.0, 1.0 + 0.01 * k);
    moving.Locate(0, data, ForceAt(X.Apply(p_arm), f_k), 0.001 * k, &out);
    ASSERT_EQ(out.status, LocationStatus::kLocated) << k;
    EXPECT_LT((out.point - p_arm).norm(), 1e-9) << k;
    EXPECT_LT((out.force - Vec3(-6.0, 0.0, 1.0 + 0.01 * k)).norm(), 1e-9) << k;
  }
  EXPECT_EQ(out.averaged, 100);
}

// At an edge the surface's normals are both sides': a line that crosses a triangle within
// 2 mm of an edge passes the friction-cone test when the force is inside the cone of the
// triangle across that edge.
TEST(ContactLocator, NearAnEdgeTheOtherSidesNormalCounts) {
  const Arm arm = MakeArm("edge");
  const Model& model = *arm.model;
  Data data(model);
  ASSERT_EQ(ForwardKinematics(model, &data, VecX::Zero(model.nq())), Status::kOk);
  const Transform X_tag = FramePose(model, data, model.FrameIndexOf("tag"));
  LinkSurfaces s = LoadLinkSurfaces(model, arm.urdf);
  AddLinkSurface(model, "tag", BoxTriangles(Vec3(0.0, 0.2, 0.0), Vec3(0.05, 0.05, 0.05)), &s);
  const LinkSurface& box = s.links[static_cast<std::size_t>(s.surface_of_frame[model.FrameIndexOf("tag")])];
  ASSERT_EQ(box.neighbours.size(), 36U);  // closed: every edge has its other triangle
  for (int n : box.neighbours) {
    EXPECT_GE(n, 0);
  }
  LocalisationOptions options;
  options.surfaces = std::make_shared<const LinkSurfaces>(std::move(s));
  options.sub_models = {model.submodels()[0].name};
  options.smoothing = 0.0;
  ContactLocator locator(model, options);
  // Into the +x face, 60 deg from its normal (outside the 45 deg cone) and 30 deg from the
  // +y face's normal, at `gap` below the edge the two faces share (y = 0.25).
  const Vec3 dir = -Vec3(std::cos(M_PI / 3), std::sin(M_PI / 3), 0.0);
  LocatedContact out;
  for (double gap : {0.001, 0.0015}) {
    const Vec3 p(0.05, 0.25 - gap, 0.01);
    locator.Locate(0, data, ForceAt(X_tag.Apply(p), X_tag.R * (10.0 * dir)), 0.0, &out);
    ASSERT_EQ(out.status, LocationStatus::kLocated) << gap;
    EXPECT_LT((out.point - p).norm(), 1e-9) << gap;
  }
  // 3 mm from the edge: the +x face's own normal decides, and nothing else is entered.
  locator.Locate(0, data, ForceAt(X_tag.Apply(Vec3(0.05, 0.247, 0.01)), X_tag.R * (10.0 * dir)),
                 0.0, &out);
  EXPECT_EQ(out.status, LocationStatus::kNotPoint);
  // An open surface (one square): its outer edges have no other triangle.
  LinkSurfaces open = LoadLinkSurfaces(model, arm.urdf);
  std::vector<Vec3> square = BoxTriangles(Vec3(0.0, 0.2, 0.0), Vec3(0.05, 0.05, 0.05));
  square.resize(6);
  AddLinkSurface(model, "tag", square, &open);
  const LinkSurface& sq =
      open.links[static_cast<std::size_t>(open.surface_of_frame[model.FrameIndexOf("tag")])];
  EXPECT_EQ(std::count(sq.neighbours.begin(), sq.neighbours.end(), -1), 4);  // the diagonal joins
}

TEST(ContactLocator, SetupErrors) {
  const Arm arm = MakeArm("setup");
  LocalisationOptions options;
  EXPECT_THROW(ContactLocator(*arm.model, options), LocatorError);  // no surfaces
  options.surfaces = std::make_shared<const LinkSurfaces>(LoadLinkSurfaces(*arm.model, arm.urdf));
  options.sub_models = {"no_such_piece"};
  try {
    ContactLocator locator(*arm.model, options);
    ADD_FAILURE() << "accepted an unknown sub-model";
  } catch (const LocatorError& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_piece"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find(arm.model->submodels()[0].name), std::string::npos);
  }
  options.sub_models = {arm.model->submodels()[0].name, arm.model->submodels()[0].name};
  EXPECT_THROW(ContactLocator(*arm.model, options), LocatorError);
}

// --- The iCub -------------------------------------------------------------------------------

const LinkSurfaces& IcubSurfaces() {
  static const LinkSurfaces surfaces =
      LoadLinkSurfaces(Icub(4), resolver::ResolveRobotModel("iCubGenova04"));
  return surfaces;
}

std::string SubModelOf(const Model& model, const std::string& frame) {
  return model.submodels()[static_cast<std::size_t>(model.SubModelOfFrame(model.FrameIndexOf(frame)))]
      .name;
}

TEST(ContactLocator, IcubSurfacesLoadAndListLinksWithoutGeometry) {
  const Model& model = Icub(4);
  const LinkSurfaces& s = IcubSurfaces();
  EXPECT_GT(s.links.size(), 30U);
  for (const char* link : {"l_forearm", "r_forearm", "l_upper_arm", "l_lower_leg", "chest",
                           "l_hand", "root_link", "head"}) {
    const int i = s.surface_of_frame[static_cast<std::size_t>(model.FrameIndexOf(link))];
    ASSERT_GE(i, 0) << link;
    EXPECT_GT(s.links[static_cast<std::size_t>(i)].triangles(), 10) << link;
  }
  // Massless frames have no geometry and are listed.
  EXPECT_NE(std::find(s.without_geometry.begin(), s.without_geometry.end(), "l_sole"),
            s.without_geometry.end());
}

/// A forearm poke: a point on the forearm's mesh (a triangle's centroid), a force of 5-20 N
/// within 30 degrees of the inward normal; the residual synthesised with RNEA through the
/// sensors. Returns false when the triangle is not the first entry of its line (then a real
/// pusher could not reach it: not a valid poke).
TEST(ContactLocator, IcubForearmPokesThroughTheEstimator) {
  const Model& model = Icub(4);
  const std::string left_arm = SubModelOf(model, "l_forearm");
  EstimatorOptions options = OptionsWithFrames(kFiveContacts);
  EstimatorOptions fixed_frames = options;
  options.localisation.surfaces = std::shared_ptr<const LinkSurfaces>(&IcubSurfaces(), [](auto*) {});
  options.localisation.sub_models = {left_arm};
  Estimator estimator(model, options);
  Estimator fixed(model, fixed_frames);
  ASSERT_NE(estimator.locator(), nullptr);
  EstimatorInput in = estimator.MakeInput();
  EstimatorOutput out = estimator.MakeOutput();
  EstimatorOutput out_fixed = fixed.MakeOutput();
  ASSERT_EQ(out.located.size(), 1U);
  EXPECT_TRUE(out_fixed.located.empty());

  const FrameIndex forearm = model.FrameIndexOf("l_forearm");
  const LinkSurface& surface =
      IcubSurfaces().links[static_cast<std::size_t>(IcubSurfaces().surface_of_frame[forearm])];
  const JointIndex wrist = *model.FindJoint("l_wrist_pitch");
  const JointIndex elbow = *model.FindJoint("l_elbow");
  std::mt19937 rng(12);
  std::uniform_int_distribution<int> pick(0, surface.triangles() - 1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int pokes = 0, on_link = 0, on_link_located = 0, near = 0, among = 0;
  double worst_fixed_wrist = 0.0;
  for (int k = 0; k < 400 && pokes < 40; ++k) {
    const int tri = pick(rng);
    const Vec3 n = surface.normals[static_cast<std::size_t>(tri)];
    if (n.isZero()) {
      continue;
    }
    const Vec3 p_body = (surface.vertices[3 * tri] + surface.vertices[3 * tri + 1] +
                         surface.vertices[3 * tri + 2]) / 3.0;
    // Force: magnitude 5-20 N, within 30 deg of -n.
    const Vec3 a = n.unitOrthogonal();
    const Vec3 b = n.cross(a);
    const double tilt = std::acos(1.0 - u(rng) * (1.0 - std::cos(M_PI / 6)));
    const double az = 2.0 * M_PI * u(rng);
    const Vec3 dir = -(std::cos(tilt) * n + std::sin(tilt) * (std::cos(az) * a + std::sin(az) * b));
    const Vec3 f_body = (5.0 + 15.0 * u(rng)) * dir;
    double te = 0.0;
    // Only reachable points: the first entry of the poke's line into the forearm itself.
    if (!FirstEntry(surface, p_body - dir, dir, &te) || std::abs(te - 1.0) > 1e-9) {
      continue;
    }
    // Truth: RNEA with the poke as an external wrench at the forearm frame (its coordinates).
    State state = RestingState(model);
    const Frame& fr = model.frames()[static_cast<std::size_t>(forearm)];
    const Vec3 p_link = fr.X_body_frame.Inverse().Apply(p_body);
    const Vec3 f_link = fr.X_body_frame.R.transpose() * f_body;
    Vec6 F;
    F << f_link, p_link.cross(f_link);
    Data data(model);
    VecX tau(model.nq());
    const std::vector<ExternalWrench> external = {{forearm, F}};
    ASSERT_EQ(Rnea(model, &data, state.q, state.dq, state.ddq, state.base, external, tau),
              Status::kOk);
    std::vector<Vec6> readings(model.sensors().size());
    for (std::size_t i = 0; i < readings.size(); ++i) {
      ASSERT_EQ(SensorWrench(model, data, static_cast<SensorIndex>(i), &readings[i]), Status::kOk);
    }
    Mat6X J(6, model.nq());
    ASSERT_EQ(FrameJacobian(model, data, forearm, JacobianFrame::kLocal, J), Status::kOk);
    const VecX tau_e = J.transpose() * F;
    FillInput(state, readings, &in);
    ASSERT_EQ(estimator.Estimate(in, &out), Status::kOk);
    ASSERT_EQ(fixed.Estimate(in, &out_fixed), Status::kOk);
    ++pokes;
    const LocatedContact& lc = out.located[0];
    if ((lc.status == LocationStatus::kLocated || lc.status == LocationStatus::kAmbiguous) &&
        lc.link == forearm) {
      ++on_link;
      const bool at_truth = (lc.point - p_link).norm() < 1e-6;
      near += at_truth ? 1 : 0;
      // A located contact is at the truth; an ambiguous one may be another entry of the line
      // into the forearm (a concave part), by the rule.
      on_link_located += lc.status == LocationStatus::kLocated ? 1 : 0;
      EXPECT_TRUE(at_truth || lc.status == LocationStatus::kAmbiguous);
      EXPECT_LT((lc.force - f_link).norm(), 1e-6);
      if (at_truth) {
        // tau_e and joint torques of the whole arm as with the true contact.
        EXPECT_LT(MaxAbs(out.external_joint_torques - tau_e), 1e-6);
        EXPECT_LT(MaxAbs(out.joint_torques - tau), 1e-6);
      }
    }
    for (int c = 0; c < lc.candidate_count; ++c) {
      among += lc.candidates[static_cast<std::size_t>(c)] == forearm ? 1 : 0;
    }
    worst_fixed_wrist = std::max(worst_fixed_wrist,
                                 std::abs(out_fixed.external_joint_torques[wrist] - tau_e[wrist]));
    EXPECT_NEAR(out_fixed.external_joint_torques[elbow], tau_e[elbow], 1e-6);
    estimator.ResetFilters();  // independent pokes: no memory between them
  }
  ASSERT_GE(pokes, 20);
  // The straight resting arm makes many lines run along it through the elbow and the upper
  // arm: those are ambiguous, and the truth is always among the candidates.
  EXPECT_EQ(among, pokes);
  EXPECT_GE(on_link, pokes * 3 / 4) << on_link << " of " << pokes;
  EXPECT_GE(near, on_link_located);
  EXPECT_GE(near, pokes * 3 / 4) << near << " of " << pokes;
  // The fixed frame (l_hand) puts a torque on the wrist that is not there.
  EXPECT_GT(worst_fixed_wrist, 0.05);

  // Nothing touches: none, and tau_e as the fixed-frame estimator's.
  const State rest = RestingState(model);
  const Truth quiet = MakeTruth(model, rest, WrenchContacts(model, {"root_link"}), rng);
  FillInput(rest, quiet.readings, &in);
  ASSERT_EQ(estimator.Estimate(in, &out), Status::kOk);
  EXPECT_EQ(out.located[0].status, LocationStatus::kNoForce);
}

TEST(ContactLocator, UnknownSubModelIsAnEstimatorSetupError) {
  EstimatorOptions options = OptionsWithFrames(kFiveContacts);
  options.localisation.surfaces = std::shared_ptr<const LinkSurfaces>(&IcubSurfaces(), [](auto*) {});
  options.localisation.sub_models = {"l_elbow_piece"};
  const std::string e = ConstructionError(Icub(4), options);
  EXPECT_NE(e.find("l_elbow_piece"), std::string::npos) << e;
}

}  // namespace
}  // namespace wbe::core::test


namespace wbe::core::test {
namespace {

// The push of config/scenarios/push_left_hand.yaml (5 N straight down at the l_hand frame's
// origin, the wrist) is not a poke on the surface: the origin is inside the hand's mesh. Its
// line enters the hand 10.4 mm above the origin and, 14 mm higher, clips a 1 mm rim of the
// forearm's mesh that overhangs the wrist: two links fit, so the plant log's samples are
// "ambiguous", rightly, and the rule picks the hand (the more head-on entry).
TEST(ContactLocator, PushLeftHandLineClipsTheForearmRim) {
  const Model& model = Icub(4);
  Data data(model);
  VecX q = VecX::Zero(model.nq());
  q[*model.FindJoint("l_shoulder_pitch")] = -0.5;
  q[*model.FindJoint("l_shoulder_roll")] = 0.4;
  q[*model.FindJoint("l_shoulder_yaw")] = 0.2;
  q[*model.FindJoint("l_elbow")] = 0.9;
  q[*model.FindJoint("torso_pitch")] = 0.1;
  ASSERT_EQ(ForwardKinematics(model, &data, q), Status::kOk);
  const FrameIndex hand = model.FrameIndexOf("l_hand");
  const FrameIndex forearm = model.FrameIndexOf("l_forearm");
  const Vec3 origin = FramePose(model, data, hand).p;
  const Vec3 down(0.0, 0.0, -5.0);  // the base is upright on its pole: base axes = world axes
  LocalisationOptions options;
  options.surfaces = std::shared_ptr<const LinkSurfaces>(&IcubSurfaces(), [](auto*) {});
  options.sub_models = {SubModelOf(model, "l_hand")};
  ContactLocator locator(model, options);
  LocatedContact out;
  locator.Locate(0, data, ForceAt(origin, down), 0.0, &out);
  ASSERT_EQ(out.status, LocationStatus::kAmbiguous);
  ASSERT_EQ(out.candidate_count, 2);
  EXPECT_EQ(out.entry_count, 2);  // one entry each: not the hand's own mesh twice, no fingers
  EXPECT_EQ(out.candidates[0], hand);
  EXPECT_EQ(out.candidates[1], forearm);
  EXPECT_NEAR((out.point_base - origin).norm(), 0.0104, 0.001);
  EXPECT_GT(out.point_base.z(), origin.z());
  // The forearm: entered and left again within 2 mm, more than 1 cm above the hand's entry.
  const LinkSurface& fs =
      IcubSurfaces().links[static_cast<std::size_t>(IcubSurfaces().surface_of_frame[forearm])];
  const Transform& X = data.X_base_body[static_cast<std::size_t>(fs.body)];
  const Vec3 p_b = X.R.transpose() * (out.point_base - X.p);
  const Vec3 d_b = X.R.transpose() * down.normalized();
  double t = 0.0;
  ASSERT_TRUE(FirstEntry(fs, p_b, d_b, &t));
  EXPECT_LT(t, -0.01);
  EXPECT_TRUE(CrossesWithin(fs, p_b, d_b, t + 1e-6, t + 0.002));  // its exit
  EXPECT_FALSE(CrossesWithin(fs, p_b, d_b, t + 0.002, 1.0));       // nothing more below
  // Noise-free, m . f = 0 exactly: not the consistency tolerance.
  EXPECT_LT(out.moment_error, 1e-12);
}

}  // namespace
}  // namespace wbe::core::test
