// The replay sample parser (service::ReplayLineParser, ../shared/spec/replay-format.md) on the
// default configuration's model and estimator: any line is either accepted with finite values
// and no error, or rejected with a reason; never a crash or an exception.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string_view>

#include "fuzz_util.hpp"
#include "service/config.hpp"
#include "service/replay_input.hpp"
#include "wbe/core/estimator.hpp"

namespace {

struct Setup {
  wbe::service::Config config = wbe::service::LoadDefaultConfig();
  wbe::core::Model model = wbe::core::Model::FromUrdfFile(
      wbe::service::ResolveModelPath(config), wbe::service::MakeModelOptions(config));
  wbe::core::Estimator estimator{model, wbe::service::MakeEstimatorOptions(config, model)};
  wbe::service::ReplayLineParser parser{estimator};
  wbe::service::ReplaySample sample = wbe::service::MakeReplaySample(estimator);
};

bool AllFinite(const wbe::core::VecX& v) { return v.allFinite(); }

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
  const std::string_view line(reinterpret_cast<const char*>(data), size);
  wbe::service::ReplaySample& s = setup->sample;
  s.error.clear();
  const bool ok = setup->parser.Parse(line, &s);
  if (ok) {
    wbe::fuzz::Require(s.error.empty(), "an accepted line has no error");
    wbe::fuzz::Require(std::isfinite(s.input.t), "t finite");
    wbe::fuzz::Require(AllFinite(s.input.q) && AllFinite(s.input.dq) && AllFinite(s.input.ddq),
                       "q, dq, ddq finite");
    const int nq = setup->model.nq();
    wbe::fuzz::Require(s.input.q.size() == nq && s.input.dq.size() == nq &&
                           s.input.ddq.size() == nq,
                       "q, dq, ddq sized nq");
    for (std::size_t i = 0; i < s.input.ft.size(); ++i) {
      wbe::fuzz::Require(s.ft_present[i] == 0 || s.input.ft[i].allFinite(), "F/T finite");
    }
  } else {
    wbe::fuzz::Require(!s.error.empty(), "a rejected line says why");
  }
  return 0;
}
