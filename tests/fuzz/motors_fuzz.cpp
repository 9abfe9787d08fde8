// The motor description reader (wbe::yaml::ParseMotors, config/motors.yaml): any text loads or
// throws wbe::yaml::ConfigError.

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz_util.hpp"
#include "wbe/yaml/config_error.hpp"
#include "wbe/yaml/motors.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    (void)wbe::yaml::ParseMotors(text, "<fuzz>");
  } catch (const wbe::yaml::ConfigError&) {
  } catch (const std::exception& e) {
    wbe::fuzz::Unexpected("motors", e);
  }
  return 0;
}
