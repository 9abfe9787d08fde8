// The URDF loader from a string (core::Model::FromUrdfString): any text either loads a model
// whose sizes agree with each other or throws core::ModelError.

#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_util.hpp"
#include "wbe/core/model.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string xml(reinterpret_cast<const char*>(data), size);
  try {
    const wbe::core::Model model = wbe::core::Model::FromUrdfString(xml, {}, "<fuzz>");
    wbe::fuzz::Require(model.nq() == static_cast<int>(model.joints().size()), "nq");
    wbe::fuzz::Require(model.nbodies() >= 1, "a model has a body");
  } catch (const wbe::core::ModelError&) {
  } catch (const std::exception& e) {
    wbe::fuzz::Unexpected("urdf", e);
  }
  return 0;
}
