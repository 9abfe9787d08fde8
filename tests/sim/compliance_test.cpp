// The compliant contact: an object of stiffness k pressed with a force F deflects F / k,
// whatever the number of contact points, and a standing robot sinks W / k into the ground.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include "sim_test_util.hpp"
#include "wbe/sim/plant.hpp"
#include "wbe/sim/simulation.hpp"

namespace wbe::sim {
namespace {

using test::Icub;

/// A free 1 kg body with the inertia of a 0.1 m cube, and a URDF collider: that cube, or a
/// sphere of radius 0.05 m (one contact point instead of a face's four).
core::Model Block(bool sphere) {
  const std::string geometry = sphere ? "<sphere radius='0.05'/>" : "<box size='0.1 0.1 0.1'/>";
  const auto file = std::filesystem::temp_directory_path() /
                    ("wbe_block_" + std::to_string(::getpid()) + (sphere ? "_s" : "_b") + ".urdf");
  std::ofstream(file) << "<robot name='block'><link name='block'><inertial><mass value='1'/>"
                         "<inertia ixx='0.0016666666666666668' iyy='0.0016666666666666668' "
                         "izz='0.0016666666666666668' ixy='0' ixz='0' iyz='0'/></inertial>"
                         "<collision><geometry>" +
                             geometry + "</geometry></collision></link></robot>";
  return core::Model::FromUrdfFile(file);
}

struct Press {
  double penetration = 0.0;    ///< [m] geometric, from the block's pose and the wall's face
  double contact_force = 0.0;  ///< [N] along -x, from Bullet's impulses (the truth)
  int points = 0;
};

/// Presses the block against a wall of stiffness k (face at x = 0.5) with a force F along +x
/// at its centre, no gravity, and returns the steady state.
Press PressAgainstWall(double F, double k, double c, bool sphere) {
  const core::Model model = Block(sphere);
  PlantOptions options;
  options.fixed_base = false;
  options.gravity_world = Vec3::Zero();
  const double half = 0.05;
  CompliantWall wall;
  wall.size = Vec3(0.05, 1.0, 1.0);
  wall.X_world_wall = Transform::FromXyzRpy(Vec3(0.5 + 0.025, 0.0, 0.0), Vec3::Zero());
  wall.stiffness = k;
  wall.damping = c;
  wall.friction = 0.5;
  options.wall = wall;
  const double reach = half;  // the cube's half edge or the sphere's radius
  options.X_world_base = Transform::FromXyzRpy(Vec3(0.5 - reach, 0.0, 0.0), Vec3::Zero());
  Plant plant(model, options);
  EXPECT_EQ(plant.colliders().size(), 1U);
  const FrameIndex frame = 0;
  const int steps = 3000;
  for (int n = 0; n < steps; ++n) {
    FrameWrench push;
    push.frame = frame;
    push.force = Vec3(F, 0.0, 0.0);
    push.world_axes = true;
    EXPECT_EQ(plant.AddExternalWrench(push), core::Status::kOk);
    EXPECT_EQ(plant.Step(), core::Status::kOk);
  }
  Press out;
  const Transform X = plant.FramePoseWorld(frame);
  out.penetration = X.p.x() + reach - 0.5;
  const PlantTruth& truth = plant.truth();
  out.contact_force = -(X.R * truth.contact_wrench[0].head<3>()).x();
  out.points = truth.contact_points;
  return out;
}

TEST(CompliantContact, AWallPressedWithAKnownForceDeflectsFOverK) {
  // m = 1 kg, k = 2000 N/m: omega = 44.7 rad/s; c = 2 sqrt(k m) (critical) makes the transient
  // after 3 s smaller than exp(-omega t) ~ 1e-58. What remains is the sequential-impulse
  // solver's residual: each contact row has cfm = 1 / (dt (dt k/n + c/n)) >= 1 / (dt c / n)
  // = n / 0.0894 kg^-1 on its diagonal against an inverse mass of at most ~4 kg^-1 (1/m plus
  // the rotational part at the cube's corners), so each Gauss-Seidel sweep contracts the error
  // by <= 4 / (4 + 11) and 30 sweeps leave < 1e-16 of it. Rounding then dominates: 1e-9 of d.
  const double F = 10.0;
  const double k = 2000.0;
  const double c = 2.0 * std::sqrt(k * 1.0);
  for (const bool sphere : {false, true}) {
    const Press press = PressAgainstWall(F, k, c, sphere);
    SCOPED_TRACE(sphere ? "a sphere on the wall" : "a face on the wall");
    EXPECT_EQ(press.points, sphere ? 1 : 4);
    EXPECT_NEAR(press.contact_force, F, 1e-9 * F) << "at rest the wall carries the push";
    EXPECT_NEAR(press.penetration, F / k, 1e-9 * F / k);
  }
  // And it is linear: twice the force, twice the deflection; a stiffer wall, less.
  EXPECT_NEAR(PressAgainstWall(2.0 * F, k, c, false).penetration, 2.0 * F / k, 1e-9 * F / k);
  EXPECT_NEAR(PressAgainstWall(F, 4.0 * k, 2.0 * c, false).penetration, F / (4.0 * k),
              1e-9 * F / k);
}

struct Standing {
  double sole_height = 0.0;  ///< mean height of the two sole frames [m]
  double penetration_mean = 0.0;
  double contact_force = 0.0;  ///< vertical, from the impulses [N]
};

/// Standing for 1 s on a ground of stiffness k (0 = rigid).
Standing StandOn(double k, double c) {
  static const ActuatorConfig actuators =
      LoadActuatorConfig(test::SourcePath("config/actuators.yaml"), Icub());
  Scenario s = LoadScenario(test::SourcePath("config/scenarios/standing.yaml"));
  s.duration = 1.0;
  s.ground_stiffness = k;
  s.ground_damping = c;
  Simulation simulation(Icub(), s, &actuators);
  while (!simulation.done()) {
    EXPECT_EQ(simulation.Step(), core::Status::kOk);
  }
  const Plant& plant = simulation.plant();
  Standing out;
  out.sole_height = 0.5 * (plant.FramePoseWorld(Icub().FrameIndexOf("l_sole")).p.z() +
                           plant.FramePoseWorld(Icub().FrameIndexOf("r_sole")).p.z());
  out.penetration_mean = simulation.truth().penetration_mean;
  for (BodyIndex b = 0; b < Icub().nbodies(); ++b) {
    const Transform X = plant.FramePoseWorld(Icub().FrameIndexOf(Icub().bodies()[b].name));
    out.contact_force += (X.R * simulation.truth().contact_wrench[b].head<3>()).z();
  }
  return out;
}

TEST(CompliantContact, AStandingRobotSinksItsWeightOverTheGroundStiffness) {
  // The ground's k is the stiffness of the robot's whole contact with it: both feet, every
  // point. (1) The contact points' mean depth is (contact force) / k: Bullet's own geometric
  // depths against the impulses. Exact at rest (the wall test above shows 1e-9); here the upper
  // body still sways slowly at 1 s (CoP moving, damper forces c/n v, the point count n
  // stepping as a corner loads or unloads), allowed 1 % (measured 0.01 % at 1e5, 0.5 % at 4e5). (2)
  // The soles sink W / k below where the rigid ground holds them (3.2 mm at 1e5 N/m). The feet tilt
  // under the offset of the centre of pressure from the middle of the sole's contact points, which
  // moves the sole frames against the mean depth by (tilt x offset), a part of W/k that does not
  // depend on k: allowed 5 % (measured 1.8 % and 2.1 %).
  const double W = Icub().total_mass() * 9.81;
  const Standing rigid = StandOn(0.0, 0.0);
  EXPECT_LT(rigid.penetration_mean, 1e-5) << "the rigid ground corrects its penetration";
  for (const double k : {1e5, 4e5}) {
    const double c = 2.0 * std::sqrt(k * Icub().total_mass());
    const Standing soft = StandOn(k, c);
    SCOPED_TRACE("k = " + std::to_string(k));
    EXPECT_NEAR(soft.contact_force, W, 0.01 * W);
    EXPECT_NEAR(soft.penetration_mean, soft.contact_force / k, 1e-2 * W / k);
    EXPECT_NEAR(rigid.sole_height - soft.sole_height, W / k, 0.05 * W / k);
    std::cout << "k " << k << ": W/k " << W / k << " mean depth " << soft.penetration_mean
              << " sole sink " << rigid.sole_height - soft.sole_height << "\n";
  }
}

}  // namespace
}  // namespace wbe::sim
