// The command parser of `wbe serve` (service/dds/command_parser.hpp) fed with decoded Command_
// messages built from the fuzz bytes, run against the default configuration's limbs and
// controllers (core::ControlCycle, as `wbe serve` builds it), and freeze_offsets' argument
// (ParseFreeze). Invariants: a refused set_mode leaves the limb's mode; an accepted one sets
// the mode asked for; the next controller step on a finite estimate gives finite motor voltages
// within the motors' limits; freeze_offsets takes exactly "", "on" and "off".

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "fuzz_util.hpp"
#include "service/config.hpp"
#include "service/controller_setup.hpp"
#include "service/dds/command_parser.hpp"

namespace {

using namespace wbe;
using namespace wbe::service::dds;

struct Setup {
  service::Config config = service::LoadDefaultConfig();
  core::Model model = core::Model::FromUrdfFile(service::ResolveModelPath(config),
                                                service::MakeModelOptions(config));
  service::ControllerSetup controllers =
      service::MakeControllerSetup(config, model, service::LimbSpecs(config));
  core::ControlCycle control{model, service::LimbSpecs(config), controllers.factory,
                             controllers.gains, controllers.unavailable};
  std::vector<std::string> limbs;
  double t = 0.0;
  Setup() {
    for (std::size_t l = 0; l < control.size(); ++l) {
      limbs.push_back(control.limb(l).name);
    }
  }
};

std::string Pick(FuzzedDataProvider& in, const std::vector<std::string>& known) {
  if (in.ConsumeIntegralInRange<int>(0, 7) != 0) {
    return known[in.ConsumeIntegralInRange<std::size_t>(0, known.size() - 1)];
  }
  std::string s = in.ConsumeRandomLengthString(16);
  return s.substr(0, s.find('\0'));
}

}  // namespace

// The model is loaded before fuzzing starts (LLVMFuzzerInitialize), so that its seconds under
// ASan at -O0 do not count against the first input's -timeout.
Setup& TheSetup() {
  static const std::unique_ptr<Setup> setup = std::make_unique<Setup>();
  return *setup;
}

extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
  (void)TheSetup();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Setup* const setup = &TheSetup();
  core::ControlCycle& control = setup->control;
  FuzzedDataProvider in(data, size);
  // The decoded message.
  static const std::vector<std::string> kCommands = {
      "set_mode",       "set_contacts",  "get_config",  "calibrate_offsets",
      "freeze_offsets", "reset_offsets", "save_offsets"};
  static const std::vector<std::string> kModes = {"off", "torque", "impedance", "on", ""};
  std::string command = Pick(in, kCommands), limb = Pick(in, setup->limbs),
              mode = Pick(in, kModes);
  const std::uint32_t ngains = in.ConsumeIntegralInRange<std::uint32_t>(0, 16);
  std::vector<double> gains(ngains);
  for (double& g : gains) {
    g = in.ConsumeBool() ? in.ConsumeFloatingPointInRange<double>(-2.0, 25.0) : fuzz::Number(in);
  }
  std::vector<std::string> frames = {Pick(in, {"l_hand", "r_hand", "l_sole"})};
  std::vector<char*> frame_ptrs = {frames[0].data()};
  msg::Command c{};
  c.request_id = in.ConsumeIntegral<std::uint64_t>();
  c.command = command.data();
  c.limb = limb.data();
  c.mode = mode.data();
  c.gains = {ngains, ngains, ngains > 0 ? gains.data() : nullptr, false};
  c.frames = {1, 1, frame_ptrs.data(), false};
  c.samples = in.ConsumeIntegral<std::uint32_t>();

  const CommandRequest request = ParseCommand(c);
  fuzz::Require(request.command == command && request.limb == limb && request.mode == mode &&
                    request.gains.size() == gains.size() && request.frames == frames &&
                    (gains.empty() || std::memcmp(request.gains.data(), gains.data(),
                                                  gains.size() * sizeof(double)) == 0),
                "ParseCommand copies the message");
  if (request.command == "freeze_offsets") {
    // freeze_offsets' argument: "" or "on" freezes, "off" resumes, anything else is refused.
    const std::optional<bool> freeze = ParseFreeze(request.mode);
    fuzz::Require(freeze.has_value() == (request.mode.empty() || request.mode == "on" ||
                                         request.mode == "off"),
                  "freeze_offsets accepts exactly '', 'on' and 'off'");
    fuzz::Require(!freeze || *freeze == (request.mode != "off"), "'off' resumes, else freezes");
  }
  fuzz::Require(IsOffsetCommand(request.command) ==
                    (request.command == "freeze_offsets" || request.command == "reset_offsets" ||
                     request.command == "save_offsets"),
                "the offset tracker's three commands");
  if (request.command != "set_mode") {
    return 0;
  }
  const int index = control.FindLimb(request.limb);
  const core::ControlMode before =
      index >= 0 ? control.mode(static_cast<std::size_t>(index)) : core::ControlMode::kOff;
  const CommandOutcome outcome = RunSetMode(control, request.limb, request.mode, request.gains);
  fuzz::Require(outcome.success == outcome.reason.empty(), "a refusal says why, only it");
  if (index < 0) {
    fuzz::Require(!outcome.success, "an unknown limb is refused");
    return 0;
  }
  const auto l = static_cast<std::size_t>(index);
  if (!outcome.success) {
    fuzz::Require(control.mode(l) == before, "a refused set_mode leaves the mode");
    return 0;
  }
  fuzz::Require(core::ToString(control.mode(l)) == request.mode, "the mode asked for");
  // The next step on a finite estimate: finite voltages within the motors' limits.
  const core::VecX q = core::VecX::Constant(setup->model.nq(), 0.1);
  const core::VecX tau_ext = core::VecX::Zero(setup->model.nq());
  setup->t += 0.001;
  (void)control.Sample(setup->t, true, q, tau_ext, core::Vec3(0.0, 0.0, -9.81));
  const core::VecX& u = control.motor_voltages(l);
  fuzz::Require(u.allFinite(), "finite motor voltages");
  if (control.controller(l) != nullptr) {
    const core::VecX& limit = control.controller(l)->params().voltage_limit;
    fuzz::Require((u.array().abs() <= limit.array() + 1e-9).all(), "within the voltage limit");
  }
  return 0;
}
