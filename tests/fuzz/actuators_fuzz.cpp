// The plant's actuator reader (sim::ParseActuatorConfig, config/actuators.yaml) against the
// iCub model: any text loads or throws a ConfigError.

#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_util.hpp"
#include "wbe/sim/actuators.hpp"

// The model is loaded before fuzzing starts (LLVMFuzzerInitialize), so that its seconds under
// ASan at -O0 do not count against the first input's -timeout.
extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
  (void)wbe::fuzz::Icub();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace wbe;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    (void)sim::ParseActuatorConfig(text, fuzz::Icub(), "<fuzz>", "/nonexistent/wbe-fuzz");
  } catch (const yaml::ConfigError&) {
  } catch (const std::exception& e) {
    fuzz::Unexpected("actuators", e);
  }
  return 0;
}
