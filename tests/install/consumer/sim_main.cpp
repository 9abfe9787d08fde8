// A consumer of the installed wbe::sim: builds the Bullet plant of the model given, fixed base,
// holds it with the gravity torques for 10 steps, and checks the plant's truth stays at rest.
//   wbe_consumer_sim <path/to/model.urdf>

#include <iostream>

#include "wbe/core/dynamics.hpp"
#include "wbe/core/model.hpp"
#include "wbe/sim/plant.hpp"

int main(int argc, char** argv) {
  using namespace wbe;
  if (argc != 2) {
    std::cerr << "usage: wbe_consumer_sim <path/to/model.urdf>\n";
    return 2;
  }
  try {
    const core::Model model = core::Model::FromUrdfFile(argv[1]);
    sim::PlantOptions options;
    options.urdf_colliders = false;
    sim::Plant plant(model, options);
    const core::VecX zero = core::VecX::Zero(model.nq());
    plant.SetState(zero, zero, options.X_world_base);
    core::Data data(model);
    core::VecX gravity(model.nq());
    if (core::Rnea(model, &data, zero, zero, zero,
                   core::BaseMotion::Fixed(options.gravity_world), {}, gravity) !=
        core::Status::kOk) {
      std::cerr << "wbe_consumer_sim: Rnea failed\n";
      return 1;
    }
    for (int step = 0; step < 10; ++step) {
      (void)plant.SetJointTorques(gravity);
      if (plant.Step() != core::Status::kOk) {
        std::cerr << "wbe_consumer_sim: Step failed\n";
        return 1;
      }
    }
    const double drift = plant.truth().q.cwiseAbs().maxCoeff();
    std::cout << "wbe_consumer_sim: max |q| after 10 steps held by g(q): " << drift << " rad\n";
    if (!(drift < 1e-3)) {
      std::cout << "wbe_consumer_sim: FAILED\n";
      return 1;
    }
  } catch (const std::exception& e) {
    std::cerr << "wbe_consumer_sim: " << e.what() << "\n";
    return 1;
  }
  std::cout << "wbe_consumer_sim: all checks passed\n";
  return 0;
}
