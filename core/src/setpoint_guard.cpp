#include "wbe/core/setpoint_guard.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace wbe::core {

namespace {

/// Jitter tolerated before a sample counts as late [periods].
constexpr double kLateAfterPeriods = 1.5;

}  // namespace

std::string_view ToString(SetpointState state) {
  switch (state) {
    case SetpointState::kControl:
      return "control";
    case SetpointState::kHold:
      return "hold";
    case SetpointState::kRamp:
      return "ramp";
    case SetpointState::kZero:
      return "zero";
  }
  return "unknown";
}

SetpointGuard::SetpointGuard(const SetpointGuardOptions& options) : options_(options) {
  const auto fail = [](const std::string& what) {
    throw std::invalid_argument("setpoint guard: " + what);
  };
  if (!std::isfinite(options.period) || options.period <= 0.0) {
    fail("period must be > 0 s, got " + std::to_string(options.period));
  }
  if (!std::isfinite(options.grace_periods) || options.grace_periods < 0.0) {
    fail("grace_periods must be >= 0, got " + std::to_string(options.grace_periods));
  }
  if (!std::isfinite(options.ramp_time) || options.ramp_time < 0.0) {
    fail("ramp_time must be >= 0 s, got " + std::to_string(options.ramp_time));
  }
  if (options.resume_samples < 1) {
    fail("resume_samples must be >= 1, got " + std::to_string(options.resume_samples));
  }
}

double SetpointGuard::ramp_start() const {
  return last_fresh_ + (1.0 + options_.grace_periods) * options_.period;
}

void SetpointGuard::Sample(double now, bool fresh) {
  const bool late = sampled_ && now - last_sample_ > kLateAfterPeriods * options_.period;
  if (late) {
    ++counts_.late_samples;
  }
  sampled_ = true;
  last_sample_ = now;
  (void)Tick(now);
  if (!fresh) {
    fresh_run_ = 0;
    return;
  }
  if (state_ == SetpointState::kControl || state_ == SetpointState::kHold) {
    state_ = SetpointState::kControl;
  } else {
    fresh_run_ = late ? 1 : fresh_run_ + 1;
    if (fresh_run_ < options_.resume_samples) {
      return;
    }
    fresh_run_ = 0;
    state_ = SetpointState::kControl;
    ++counts_.resumes;
  }
  started_ = true;
  last_fresh_ = now;
  scale_ = 1.0;
}

bool SetpointGuard::Tick(double now) {
  if (!started_ || state_ == SetpointState::kZero) {
    return false;
  }
  const double before = scale_;
  const double ramp_at = ramp_start();
  if (now > ramp_at) {
    if (state_ != SetpointState::kRamp) {
      if (state_ == SetpointState::kControl && options_.grace_periods > kLateAfterPeriods - 1.0) {
        ++counts_.holds;  // a late call skipped the hold, which still happened
      }
      ++counts_.ramps;
      fresh_run_ = 0;
    }
    // Zero from the deadline on exactly (not a rounding error's worth of voltage after it).
    const bool over = now >= ramp_at + options_.ramp_time;
    const double s = over ? 0.0 : 1.0 - (now - ramp_at) / options_.ramp_time;
    if (s > 0.0) {
      state_ = SetpointState::kRamp;
      scale_ = s;
    } else {
      state_ = SetpointState::kZero;
      scale_ = 0.0;
    }
  } else if (state_ == SetpointState::kControl &&
             now - last_fresh_ > kLateAfterPeriods * options_.period) {
    state_ = SetpointState::kHold;
    ++counts_.holds;
  }
  return scale_ != before;
}

void SetpointGuard::Zero() {
  if (!started_) {
    return;
  }
  if (state_ != SetpointState::kZero) {
    if (state_ != SetpointState::kRamp) {
      ++counts_.ramps;  // the deadline reached at once: a ramp of no length
    }
    state_ = SetpointState::kZero;
  }
  scale_ = 0.0;
  fresh_run_ = 0;
}

}  // namespace wbe::core
