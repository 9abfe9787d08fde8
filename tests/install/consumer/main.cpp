// A consumer of the installed wbe::core: loads iCubGenova04 from the path given (from the file
// and from its text), estimates one sample at rest with a known 10 N push on the left hand, and
// checks the estimate against the model's own inverse dynamics. Exit 0 when every check holds.
//   wbe_consumer <path/to/iCubGenova04/model.urdf>

#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "wbe/core/dynamics.hpp"
#include "wbe/core/estimator.hpp"
#include "wbe/core/model.hpp"

namespace {

using namespace wbe::core;

int failures = 0;

void Check(bool ok, const std::string& what, double value) {
  std::cout << (ok ? "ok    " : "FAIL  ") << what << ": " << value << "\n";
  failures += ok ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: wbe_consumer <path/to/iCubGenova04/model.urdf>\n";
    return 2;
  }
  try {
    ModelOptions options;
    options.sensors = std::vector<std::string>{"l_arm_ft", "r_arm_ft", "l_leg_ft", "r_leg_ft"};
    const Model model = Model::FromUrdfFile(argv[1], options);

    // The same model from its text.
    std::ifstream file(argv[1]);
    std::stringstream text;
    text << file.rdbuf();
    const Model from_text = Model::FromUrdfString(text.str(), options, "iCubGenova04 (text)");
    Check(from_text.nq() == model.nq() && from_text.nbodies() == model.nbodies() &&
              from_text.total_mass() == model.total_mass(),
          "FromUrdfString gives the same model, nq", from_text.nq());
    Check(model.nq() == 32, "iCubGenova04 moving joints", model.nq());
    Check(std::abs(model.total_mass() - 33.06) < 0.01, "iCubGenova04 mass [kg]",
          model.total_mass());

    // Truth: the robot held at its base, at rest, a 10 N push on the left hand. The F/T
    // readings are what the model predicts for it.
    const int n = model.nq();
    const VecX zero = VecX::Zero(n);
    const BaseMotion base = BaseMotion::Fixed(Vec3(0.0, 0.0, -9.81));
    const FrameIndex hand = model.FrameIndexOf("l_hand");
    Vec6 push = Vec6::Zero();
    push << 3.0, -4.0, 8.0, 0.0, 0.2, 0.0;
    Data data(model);
    const std::vector<ExternalWrench> external = {{hand, push}};
    VecX tau(n);
    if (Rnea(model, &data, zero, zero, zero, base, external, tau) != Status::kOk) {
      std::cerr << "wbe_consumer: Rnea failed\n";
      return 1;
    }
    std::vector<Vec6> readings(model.sensors().size());
    for (std::size_t s = 0; s < readings.size(); ++s) {
      (void)SensorWrench(model, data, static_cast<SensorIndex>(s), &readings[s]);
    }
    Mat6X J(6, n);
    (void)FrameJacobian(model, data, hand, JacobianFrame::kLocal, J);
    const VecX tau_e = J.transpose() * push;

    EstimatorOptions estimator_options;
    estimator_options.default_contact_frames = {"root_link", "l_hand", "r_hand", "l_sole",
                                                "r_sole"};
    Estimator estimator(model, estimator_options);
    EstimatorInput in = estimator.MakeInput();
    EstimatorOutput out = estimator.MakeOutput();
    in.q = zero;
    in.dq = zero;
    in.ddq = zero;
    in.imu = base;
    in.ft = readings;
    const Status status = estimator.Estimate(in, &out);
    Check(status == Status::kOk, "Estimate status", static_cast<double>(status));
    if (status != Status::kOk) {
      return 1;
    }
    Vec6 hand_wrench = Vec6::Zero();
    Vec3 root_force = Vec3::Zero();
    for (std::size_t c = 0; c < out.contacts.size(); ++c) {
      if (out.contacts[c].frame == hand) {
        hand_wrench = out.contact_wrenches[c];
      } else if (out.contacts[c].frame == model.FrameIndexOf("root_link")) {
        root_force = out.contact_wrenches[c].head<3>();
      }
    }
    Check((hand_wrench - push).cwiseAbs().maxCoeff() < 1e-6, "left hand wrench error [N]",
          (hand_wrench - push).cwiseAbs().maxCoeff());
    Check((out.external_joint_torques - tau_e).cwiseAbs().maxCoeff() < 1e-6,
          "tau_e error [N m]", (out.external_joint_torques - tau_e).cwiseAbs().maxCoeff());
    Check(tau_e.cwiseAbs().maxCoeff() > 0.1, "tau_e is not trivially zero [N m]",
          tau_e.cwiseAbs().maxCoeff());
    Check((out.joint_torques - tau).cwiseAbs().maxCoeff() < 1e-6, "joint torque error [N m]",
          (out.joint_torques - tau).cwiseAbs().maxCoeff());
    // Force balance: the base holds the weight minus the push (root_link axes, z up).
    const Vec3 push_base = FramePose(model, data, hand).R * push.head<3>();
    const Vec3 residual = root_force + push_base - Vec3(0.0, 0.0, model.total_mass() * 9.81);
    Check(residual.cwiseAbs().maxCoeff() < 1e-6, "root_link force balance error [N]",
          residual.cwiseAbs().maxCoeff());
  } catch (const std::exception& e) {
    std::cerr << "wbe_consumer: " << e.what() << "\n";
    return 1;
  }
  std::cout << (failures == 0 ? "wbe_consumer: all checks passed\n" : "wbe_consumer: FAILED\n");
  return failures == 0 ? 0 : 1;
}
