#pragma once
/// The parts of the dds section that tune `wbe serve`'s cost (docs/serve_performance.md):
/// dds.outputs (per-topic rates) and dds.realtime (scheduling, memory locking, affinity).
/// Setup only: allocates and throws ConfigError naming the file, the line and the key.

#include <string>
#include <vector>

#include "service/config.hpp"
#include "wbe/yaml/strict_yaml.hpp"

namespace wbe::service {

/// The topics dds.outputs accepts, relative to dds.topic_prefix.
/// ft_offsets (docs/offset_tracking.md) defaults to dds.status_rate_hz; the others to every sample.
inline constexpr const char* kRatedOutputs[] = {"estimate", "joint_torques", "external_torques",
                                                "contacts", "ft_offsets"};

/// Setup: dds.outputs: {<topic>: {rate_hz: R}} with R >= 0.
void ReadOutputRates(const yaml::Reader& reader, const YAML::Node& node, const std::string& path,
                     std::vector<OutputRate>* rates);
/// Setup: dds.realtime: {enabled, priority, cpu, lock_memory}.
void ReadRealtime(const yaml::Reader& reader, const YAML::Node& node, const std::string& path,
                  RealtimeConfig* realtime);

/// Setup: every how many samples `topic` is written at `sample_period` [s]: 1 when it is not
/// listed, 0 for rate 0 (never). Throws ConfigError at the rate's location when the rate is
/// above the sample rate or does not divide it (say which rates would).
int OutputEvery(const DdsConfig& dds, const std::string& topic, double sample_period);

}  // namespace wbe::service
