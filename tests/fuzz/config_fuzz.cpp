// The service configuration reader (service::LoadConfigFromString, config/icub.yaml) and its
// second stage against the iCub model (ValidateAgainstModel, MakeEstimatorOptions): any text
// loads or throws service::ConfigError. Relative paths resolve in a directory that does not
// exist, so `controller.motors` reads nothing but what the text names absolutely.

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz_util.hpp"
#include "service/config.hpp"

// The model is loaded before fuzzing starts (LLVMFuzzerInitialize), so that its seconds under
// ASan at -O0 do not count against the first input's -timeout.
extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
  (void)wbe::fuzz::Icub();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace wbe;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const service::Config config =
        service::LoadConfigFromString(text, "<fuzz>", "/nonexistent/wbe-fuzz");
    service::ValidateAgainstModel(config, fuzz::Icub());
    (void)service::MakeEstimatorOptions(config, fuzz::Icub());
  } catch (const service::ConfigError&) {
  } catch (const std::exception& e) {
    fuzz::Unexpected("config", e);
  }
  return 0;
}
