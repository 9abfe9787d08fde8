#pragma once

#include <stdexcept>

namespace wbe::sim {

/// Thrown for a bad scenario or actuator file; what() reads "file:line:col: key 'a.b': why".
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace wbe::sim
