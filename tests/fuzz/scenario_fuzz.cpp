// The scenario reader (sim::ParseScenario, config/scenarios/*.yaml): any text loads or throws a
// ConfigError.

#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_util.hpp"
#include "wbe/sim/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace wbe;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    (void)sim::ParseScenario(text, "<fuzz>", "/nonexistent/wbe-fuzz");
  } catch (const yaml::ConfigError&) {
  } catch (const std::exception& e) {
    fuzz::Unexpected("scenario", e);
  }
  return 0;
}
