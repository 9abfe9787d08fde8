#pragma once
/// Helpers for the DDS tests: loopback-only domains (each test its own id, 10..59), waiting
/// for matches and samples without timing assertions (a generous timeout only avoids hangs).

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "service/dds/dds.hpp"

namespace wbe::service::dds::testing {

/// Upper bound for any wait in these tests; only reached when something is broken.
inline constexpr std::chrono::seconds kPatience{20};

/// Polls `ready` until it holds or kPatience passes; returns whether it held.
template <class F>
bool WaitFor(F ready) {
  const auto end = std::chrono::steady_clock::now() + kPatience;
  while (std::chrono::steady_clock::now() < end) {
    if (ready()) {
      return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return ready();
}

/// Takes one sample from `reader`, waiting up to kPatience.
template <class T>
bool TakeOne(const Reader<T>& reader, Sample<T>* sample) {
  dds_sample_info_t info{};
  return WaitFor([&] { return reader.Take(sample, &info) == 1; });
}

}  // namespace wbe::service::dds::testing
