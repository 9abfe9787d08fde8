#pragma once
/// Shared pieces of the libFuzzer targets (docs/fuzzing.md): the iCub model and configuration
/// they parse against, numbers drawn from the fuzz bytes with the awkward values over-weighted,
/// and Require, which turns a broken invariant (a silent wrong answer) into a crash the fuzzer
/// reports.

#include <fuzzer/FuzzedDataProvider.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <limits>
#include <string>

#include "wbe/core/model.hpp"

namespace wbe::fuzz {

/// The default robot (iCubGenova04 from .deps, as the tests load it), built once.
const core::Model& Icub();

/// Aborts with `what` when `ok` is false: the fuzzer records the input as a crash.
inline void Require(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "fuzz invariant broken: %s\n", what);
    std::abort();
  }
}

/// Aborts naming an exception that a parser should not let out (it documents another type).
[[noreturn]] inline void Unexpected(const char* target, const std::exception& e) {
  std::fprintf(stderr, "%s: unexpected exception: %s\n", target, e.what());
  std::abort();
}

/// A double from the bytes: one time in four NaN, an infinity, -0, a huge or a tiny value.
inline double Number(FuzzedDataProvider& in) {
  switch (in.ConsumeIntegralInRange<int>(0, 11)) {
    case 0:
      return std::numeric_limits<double>::quiet_NaN();
    case 1:
      return in.ConsumeBool() ? std::numeric_limits<double>::infinity()
                              : -std::numeric_limits<double>::infinity();
    case 2:
      return in.ConsumeBool() ? -0.0 : std::numeric_limits<double>::denorm_min();
    default:
      return in.ConsumeFloatingPoint<double>();
  }
}

}  // namespace wbe::fuzz
