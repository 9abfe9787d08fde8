#include "service/serve_config.hpp"

#include <cmath>
#include <algorithm>
#include <cstdio>
#include <iterator>

namespace wbe::service {

void ReadOutputRates(const yaml::Reader& reader, const YAML::Node& node, const std::string& path,
                     std::vector<OutputRate>* rates) {
  const std::vector<std::string> allowed(std::begin(kRatedOutputs), std::end(kRatedOutputs));
  reader.ForEachKey(node, path, allowed,
                    [&](const std::string& topic, const YAML::Node& value,
                        const std::string& topic_path) {
                      OutputRate rate;
                      bool given = false;
                      rate.topic = topic;
                      rate.where = reader.KeyWhere(topic_path);
                      reader.ForEachKey(value, topic_path, {"rate_hz"},
                                        [&](const std::string&, const YAML::Node& r,
                                            const std::string& r_path) {
                                          rate.rate_hz = reader.Positive(r, r_path, true);
                                          rate.where = reader.Where(r, r_path);
                                          given = true;
                                        });
                      if (!given) {
                        reader.Fail(value, topic_path, "expected rate_hz");
                      }
                      rates->push_back(std::move(rate));
                    });
}

void ReadRealtime(const yaml::Reader& reader, const YAML::Node& node, const std::string& path,
                  RealtimeConfig* realtime) {
  reader.ForEachKey(node, path, {"enabled", "priority", "cpu", "lock_memory"},
                    [&](const std::string& key, const YAML::Node& value,
                        const std::string& key_path) {
                      if (key == "enabled") {
                        realtime->enabled = reader.Bool(value, key_path);
                      } else if (key == "priority") {
                        realtime->priority = reader.Integer(value, key_path, 1, 99);
                      } else if (key == "cpu") {
                        realtime->cpu = reader.Integer(value, key_path, -1, 1023);
                      } else if (key == "lock_memory") {
                        realtime->lock_memory = reader.Bool(value, key_path);
                      }
                    });
}

int OutputEvery(const DdsConfig& dds, const std::string& topic, double sample_period) {
  for (const OutputRate& rate : dds.output_rates) {
    if (rate.topic != topic) {
      continue;
    }
    if (rate.rate_hz == 0.0) {
      return 0;
    }
    const double sample_rate = 1.0 / sample_period;
    const double ratio = sample_rate / rate.rate_hz;
    const long every = std::lround(ratio);
    if (every < 1 || std::abs(ratio - static_cast<double>(every)) > 1e-6 * ratio) {
      char text[160];
      const long below = std::max(1L, static_cast<long>(std::floor(ratio)));
      std::snprintf(text, sizeof(text),
                    ": %g Hz is not the sample rate (%g Hz) divided by a whole number; "
                    "%g Hz or %g Hz would be",
                    rate.rate_hz, sample_rate, sample_rate / static_cast<double>(below),
                    sample_rate / static_cast<double>(below + 1));
      throw ConfigError(rate.where.Describe() + text);
    }
    return static_cast<int>(every);
  }
  return 1;
}

}  // namespace wbe::service
