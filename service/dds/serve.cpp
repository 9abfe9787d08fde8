#include "service/dds/serve.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <exception>
#include <optional>
#include <thread>

#include "service/controller_setup.hpp"
#include "service/dds/serve_commands.hpp"
#include "service/dds/serve_diagnostics.hpp"
#include "service/dds/serve_inputs.hpp"
#include "service/dds/serve_offsets.hpp"
#include "service/dds/serve_outputs.hpp"
#include "service/dds/serve_status.hpp"
#include "wbe/core/control_cycle.hpp"
#include "wbe/core/cycle.hpp"

namespace wbe::service::dds {

namespace {

using SteadyTime = std::chrono::steady_clock::time_point;

double Seconds(std::chrono::steady_clock::duration d) {
  return std::chrono::duration<double>(d).count();
}

std::chrono::steady_clock::duration Duration(double seconds) {
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(seconds));
}

}  // namespace

Topics::Topics(const DdsConfig& dds, const core::Model& model)
    : Topics(dds, [&] {
        std::vector<std::string> names;
        for (const core::FtSensor& s : model.sensors()) {
          names.push_back(s.name);
        }
        return names;
      }()) {}

Topics::Topics(const DdsConfig& dds, std::vector<std::string> sensor_names)
    : prefix(dds.topic_prefix) {
  joint_states = dds.input_prefix + "joint_states";
  joint_accelerations = dds.input_prefix + "dynamic_joint_states";
  imu_acceleration = dds.input_prefix + "imu_acceleration";
  imu = dds.input_prefix + "imu";
  for (const std::string& s : sensor_names) {
    ft.push_back(dds.input_prefix + "ft/" + s);
  }
  joint_torques = prefix + "joint_torques";
  status = prefix + "status";
  command = prefix + "command";
  command_reply = prefix + "command_reply";
  setpoints_done = prefix + "setpoints_done";
  estimate = prefix + "estimate";
  ft_offsets = prefix + "ft_offsets";
}

QosSpec InputQos(const DdsConfig& dds) {
  QosSpec q;
  q.reliable = dds.input_reliability == DdsReliability::kReliable;
  // Deep enough that a burst (every input of one step arriving together) is never overwritten
  // before the service takes it.
  q.depth = std::max(dds.history_depth, 16);
  return q;
}

QosSpec OutputQos(const DdsConfig& dds) {
  QosSpec q;
  q.reliable = dds.reliability == DdsReliability::kReliable;
  q.depth = dds.history_depth;
  return q;
}

QosSpec StatusQos() {
  QosSpec q;
  q.reliable = true;
  q.depth = 1;
  q.transient_local = true;  // a late `wbe echo` still sees the latest status
  return q;
}

QosSpec CommandQos() {
  QosSpec q;
  q.reliable = true;
  q.depth = 16;
  return q;
}

/// The service: the DDS front end of core::EstimationCycle and core::ControlCycle.
struct Service::Impl {
  Config config;
  const core::Model& model;
  Topics topics;
  ServiceCounters counters;
  ServeLog log;
  double period;  ///< estimator.sample_period [s]
  std::chrono::steady_clock::duration stale_limit;  ///< stale_periods * period
  std::chrono::steady_clock::duration status_period;

  core::EstimationCycle cycle;
  core::ControlCycle control;

  Participant participant;
  WaitSet waitset;
  WaitSet idle_waitset;  ///< commands and the guard only: the service's thread (dds.cycle listener)
  ServeInputs inputs;
  ServeOutputs outputs;
  ServeOffsets offsets;
  ServeStatus status;
  ServeCommands commands;
  std::optional<ServeDiagnostics> diagnostics;  ///< none when dds.diagnostics.rate_hz is 0
  std::chrono::steady_clock::duration diagnostics_period{};
  SteadyTime next_diagnostics{};

  // The latest joint state.
  bool joint_received = false;
  StampParts joint_stamp = kNoStamp;
  double joint_t = 0.0;
  SteadyTime last_joint_arrival{};
  SteadyTime next_status{};

  Impl(const Config& c, const core::Model& m, std::FILE* log_file, Clock clock,
       ControllerSetup controllers)
      : config(c),
        model(m),
        topics(c.dds, m),
        log(log_file,
            clock ? std::move(clock) : Clock([] { return std::chrono::steady_clock::now(); })),
        period(c.estimator.sample_period),
        stale_limit(Duration(c.dds.stale_periods * c.estimator.sample_period)),
        status_period(Duration(1.0 / c.dds.status_rate_hz)),
        cycle(m, MakeEstimatorOptions(c, m)),
        control(m, LimbSpecs(c), std::move(controllers.factory), controllers.gains,
                controllers.unavailable),
        participant(c.dds.domain_id, c.dds.security_dir),
        waitset(participant),
        idle_waitset(participant),
        inputs(participant, topics, c, m, &waitset),
        outputs(participant, topics, c, m),
        offsets(participant, topics, config, &cycle),
        status(participant, topics, inputs, control),
        commands(participant, topics,
                 ServeCommands::Target{config, cycle, control, [this] { ContactsChanged(); },
                                       [this]() -> const std::vector<std::string>& {
                                         return outputs.contact_names();
                                       },
                                       &offsets},
                 &waitset) {
    if (c.dds.diagnostics_rate_hz > 0.0) {
      diagnostics.emplace(participant, c.dds.diagnostics_topic, topics, inputs, m);
      diagnostics_period = Duration(1.0 / c.dds.diagnostics_rate_hz);
    }
    ContactsChanged();
    core::SetpointGuardOptions late = c.controller.late_samples;
    late.period = c.estimator.sample_period;
    control.SetGuard(late);
    if (!controllers.unavailable.empty()) {
      log.Note("%s: every limb has mode 'off' only", controllers.unavailable.c_str());
    } else {
      for (std::size_t l = 0; l < control.size(); ++l) {
        if (!control.unavailable(l).empty()) {
          log.Note("limb %s has no controller (mode 'off' only): %s",
                   control.limb(l).name.c_str(), control.unavailable(l).c_str());
        }
      }
    }
    if (offsets.enabled()) {
      log.Note("offset tracking on: %s%s", offsets.file().empty() ? "no offsets file" :
               offsets.file().c_str(), offsets.file().empty() ? " (save_offsets cannot save)" :
               offsets.loaded() ? " loaded (trusted start)" : " not found yet (first run)");
    }
    next_status = log.now();
    next_diagnostics = next_status;
    commands.AttachTo(&idle_waitset);
  }

  // dds.cycle listener (Run only): a joint state's cycle runs on the receive thread that
  // delivered it. `busy` makes that thread and the service's thread take turns without waiting
  // on each other: whoever finds it set leaves the work to the one that holds it.
  std::atomic<bool> busy{false};
  std::atomic<bool> failed{false};
  std::exception_ptr failure;  ///< what failed on the receive thread (set before `failed`)

  static void OnJointState(dds_entity_t /*reader*/, void* arg) noexcept {
    static_cast<Impl*>(arg)->ReceiveThreadCycle();
  }

  /// Cycle, on Cyclone's receive thread: the steady state only (a sample after the first of a
  /// start or a stale spell, which may wait for its sensors: the service's thread does those).
  /// Busy or not the steady state: wakes the service's thread, which takes the sample.
  void ReceiveThreadCycle() noexcept {
    if (busy.exchange(true, std::memory_order_acquire)) {
      idle_waitset.Trigger();
      return;
    }
    try {
      if (joint_received && !counters.inputs_stale) {
        counters.receive_thread_cycles += TakeInputs();
      } else {
        idle_waitset.Trigger();
      }
    } catch (...) {
      if (!failed.load(std::memory_order_relaxed)) {
        failure = std::current_exception();
        failed.store(true, std::memory_order_release);
      }
      idle_waitset.Trigger();
    }
    busy.store(false, std::memory_order_release);
  }

  /// dds.cycle listener: when the service's thread must look next. While joint states come on
  /// time the receive thread does the cycles, so that is when the next one would be late (1.5
  /// periods after the last), or the status or diagnostics are due; otherwise (none yet, late,
  /// stale) every `half` a period, as the wait set's loop, for the setpoint guard and the
  /// staleness check.
  SteadyTime NextWake(SteadyTime now, std::chrono::nanoseconds half) const {
    SteadyTime next = next_status;
    if (diagnostics) {
      next = std::min(next, next_diagnostics);
    }
    const SteadyTime late = last_joint_arrival + Duration(1.5 * period);
    const bool on_time = joint_received && !counters.inputs_stale && late > now;
    next = std::min(next, on_time ? late : now + half);
    return std::max(next, now);
  }

  /// dds.cycle listener: the service's thread waits for commands, the guard (the receive thread
  /// passing work on, a stop) or half a period, then takes its turn: whatever the receive thread
  /// left, commands, staleness, the status and diagnostics.
  void RunWithListener(const std::atomic<bool>& stop, std::chrono::nanoseconds timeout) {
    // Removed however this returns (a throw included): dds_set_listener(nullptr) waits for a
    // callback under way, so nothing runs on the receive thread after it.
    struct Installed {
      dds_entity_t reader;
      dds_listener_t* listener;
      ~Installed() {
        (void)dds_set_listener(reader, nullptr);
        dds_delete_listener(listener);
      }
    };
    dds_listener_t* listener = dds_create_listener(this);
    if (listener == nullptr) {
      throw DdsError("cannot create a DDS listener for " + inputs.joint_topic());
    }
    dds_lset_data_available(listener, &Impl::OnJointState);
    const dds_return_t rc = dds_set_listener(inputs.joint_reader_handle(), listener);
    if (rc < 0) {
      dds_delete_listener(listener);
      throw DdsError("cannot set a DDS listener on '" + inputs.joint_topic() +
                     "': " + std::string(Retcode(rc)));
    }
    const Installed installed{inputs.joint_reader_handle(), listener};
    std::chrono::nanoseconds wait = timeout;
    while (!stop.load(std::memory_order_relaxed) && !failed.load(std::memory_order_acquire)) {
      (void)idle_waitset.Wait(static_cast<dds_duration_t>(wait.count()));
      while (busy.exchange(true, std::memory_order_acquire)) {
        std::this_thread::yield();  // the receive thread is in a cycle: tens of microseconds
      }
      // Released however the turn ends: a throw here leaves the receive thread its turns
      // until the listener is removed.
      struct Turn {
        std::atomic<bool>& taken;
        ~Turn() { taken.store(false, std::memory_order_release); }
      } const turn{busy};
      Spin(std::chrono::nanoseconds(0));
      const SteadyTime now = log.now();
      wait = std::chrono::duration_cast<std::chrono::nanoseconds>(NextWake(now, timeout) - now);
    }
    if (failed.load(std::memory_order_acquire)) {
      std::rethrow_exception(failure);
    }
  }

  /// Setup (at start and after set_contacts): outputs and status follow the active contacts.
  void ContactsChanged() {
    outputs.SetContacts(cycle.estimator().contacts());
    status.SetContacts(outputs.contact_names());
  }

  /// Cycle: the setpoints for the current modes from the latest estimate when it is usable;
  /// otherwise, and when samples come late, the last ones held, ramped, then zero
  /// (core::SetpointGuard).
  void Control(SteadyTime arrival, bool valid) {
    const core::EstimatorOutput& out = cycle.output();
    // g(q) for the gravity the IMU measures (minus the base's proper acceleration, base
    // coordinates): the static load follows a tilted or accelerating base.
    // The guard's clock: the arrival time, or the sample's stamp for a lock-step plant
    // (controller.late_samples.clock).
    const double now = config.controller.late_samples_stamp_clock
                           ? joint_t
                           : Seconds(arrival.time_since_epoch());
    const core::ControlCycle::Fault fault =
        control.Sample(now, valid, cycle.input().q, out.external_joint_torques,
                       -out.base.proper_acceleration);
    if (fault.status == core::Status::kOk) {
      return;
    }
    if (fault.limb < 0) {
      log.Line(LogKey::kControl, "gravity compensation failed: setpoints zero");
    } else {
      const std::string_view why = core::ToString(fault.status);
      log.Line(LogKey::kControl, "controller of %s: %.*s: setpoints zero",
               control.limb(static_cast<std::size_t>(fault.limb)).name.c_str(),
               static_cast<int>(why.size()), why.data());
    }
  }

  /// Cycle: the F/T and IMU samples waiting, then every joint state waiting, each a cycle (both
  /// threads of dds.cycle listener, and Spin). Returns the joint states taken.
  std::uint64_t TakeInputs() {
    inputs.DrainSensors(counters.inputs_stale, &cycle.inputs(), &counters, &log);
    std::uint64_t taken = 0;
    while (inputs.TakeJointState()) {
      ProcessJointState(log.now());
      ++taken;
    }
    return taken;
  }

  /// Cycle: one joint-state sample: parse, estimate, publish.
  void ProcessJointState(SteadyTime arrival) {
    const auto start = std::chrono::steady_clock::now();
    core::EstimatorInput& in = cycle.joint_input();
    if (!inputs.ParseJointState(joint_received && !counters.inputs_stale ? joint_stamp : kNoStamp,
                                &in.q, &in.dq, &counters, &log)) {
      return;
    }
    const StampParts stamp = PartsOf(inputs.joint_state().header);
    const double t = SecondsOf(inputs.joint_state().header);
    if (counters.inputs_stale && joint_received && !After(stamp, joint_stamp)) {
      // Time restarted after a stale spell: start over as on the first sample. F/T readings
      // from before the restart (later stamps) must not pass for fresh ones.
      joint_received = false;
      inputs.Restart(stamp);
      cycle.Restart(t);
      log.Line(LogKey::kRestart, "joint-state time restarted (%.6f s after %.6f s): filters reset",
               t, joint_t);
      if (config.controller.late_samples_stamp_clock) {
        // A new run on the plant's clock: its guard starts from zero, as after a ramp
        // (resume_samples fresh samples before control).
        control.ZeroGuard();
      }
    }
    // The F/T and IMU samples of this step may have arrived meanwhile.
    inputs.DrainSensors(counters.inputs_stale, &cycle.inputs(), &counters, &log);
    if (!joint_received) {
      AwaitFirstSensors(t);
    }
    joint_stamp = stamp;
    joint_t = t;
    joint_received = true;
    last_joint_arrival = arrival;
    if (counters.inputs_stale) {
      if (counters.estimates > 0 || counters.stale_events > 0) {
        log.Line(LogKey::kRecovered, "joint states are back: estimating again");
      }
      counters.inputs_stale = false;
    }

    // sensor_msgs/JointState carries no accelerations: from <input_prefix>dynamic_joint_states
    // when a sample with this stamp came, else the cycle's difference of dq.
    const bool ddq_carried = inputs.AccelerationsFor(stamp, &in.ddq);
    const core::Status result = cycle.Run(t, ddq_carried);
    const core::EstimatorOutput& out = cycle.output();
    bool sensors_ok = cycle.assembled().imu_fresh;
    for (const core::SensorHealth h : out.sensor_health) {
      sensors_ok = sensors_ok && h == core::SensorHealth::kOk;
    }
    if (!sensors_ok) {
      ++counters.sensor_stale_samples;
    }
    counters.estimates_valid = cycle.valid();
    // Setpoints first: the latency that matters to a torque loop is sensor -> setpoint. Then the
    // consolidated estimate, the other estimates, then setpoints_done, which tells a lock-step
    // plant that every output of this sample is out.
    Control(arrival, cycle.valid());
    outputs.PublishSetpoints(control, &log);
    if (result != core::Status::kOk) {
      ++counters.estimator_errors;
      const std::string_view why = core::ToString(result);
      log.Line(LogKey::kEstimator, "the estimator rejected the sample at t = %.6f s: %.*s", t,
               static_cast<int>(why.size()), why.data());
    } else {
      ++counters.estimates;
      outputs.PublishConsolidated(stamp, cycle.valid(), cycle.assembled().imu_fresh, out, &log);
      commands.AfterSample(&log);
      outputs.PublishEstimate(stamp, out, &log);
      offsets.Publish(stamp, &log);
    }
    outputs.PublishDone(stamp);
    const double cycle_time = Seconds(std::chrono::steady_clock::now() - start);
    status.AddCycleTime(cycle_time);
    if (diagnostics) {
      diagnostics->CountSample(out, cycle_time);
    }
  }

  /// Whether the IMU and every F/T sensor hold a reading stamped t or later.
  bool SensorsAt(double t) {
    const core::CycleInputs& held = cycle.inputs();
    if (!held.imu_received() || held.imu_time() < t) {
      return false;
    }
    for (std::size_t s = 0; s < held.ft_time().size(); ++s) {
      if (!inputs.ft_received(s) || held.ft_time()[s] < t) {
        return false;
      }
    }
    return true;
  }

  /// Cycle: the first joint state after the start or a restart: its IMU and F/T samples come
  /// from other writers, in other datagrams, and may trail it (seen: several periods under
  /// load), which would withhold the first estimates for want of a fresh IMU. So wait for them,
  /// at most one period (later samples are not held up: in the steady state the sensors of a
  /// step are written before its joint state).
  void AwaitFirstSensors(double t) {
    const auto deadline = std::chrono::steady_clock::now() + Duration(period);
    while (!SensorsAt(t)) {
      const auto left = deadline - std::chrono::steady_clock::now();
      if (left <= std::chrono::steady_clock::duration::zero()) {
        return;
      }
      (void)waitset.Wait(static_cast<dds_duration_t>(
          std::chrono::duration_cast<std::chrono::nanoseconds>(left).count()));
      inputs.DrainSensors(counters.inputs_stale, &cycle.inputs(), &counters, &log);
    }
  }

  /// Cycle: estimates invalid once the joint states are late by more than stale_periods (the
  /// setpoints follow the hold-ramp-zero rule: GuardSetpoints).
  void CheckStale(SteadyTime now) {
    if (!joint_received || counters.inputs_stale) {
      return;
    }
    if (now - last_joint_arrival > stale_limit) {
      counters.inputs_stale = true;
      counters.estimates_valid = false;
      ++counters.stale_events;
      log.Line(LogKey::kStale,
               "no joint state for %.1f ms (over %.3g periods): estimates invalid, setpoints %s",
               1e3 * Seconds(now - last_joint_arrival), config.dds.stale_periods,
               std::string(core::ToString(control.output_state())).c_str());
    }
  }

  /// Cycle: no joint state: the setpoints held, ramped or zero; published when they changed
  /// or `force`.
  void GuardSetpoints(SteadyTime now, bool force) {
    if (!joint_received) {
      return;
    }
    // On the stamp clock nothing is late between samples. Once the inputs are stale
    // (dds.stale_periods of wall time) zero goes out while the spell lasts, but the guard is
    // left alone: the plant's time has not moved, and its next sample, one period on, is
    // controlled at once (a lock-step plant under load is slow between most steps; a guard
    // zeroed each time would need resume_samples after each and the limb would hardly be
    // controlled). A late next sample in the plant's time is held and ramped as ever.
    bool changed = false;
    if (config.controller.late_samples_stamp_clock) {
      if (!counters.inputs_stale) {
        return;
      }
      changed = !control.outputs_zeroed();
      control.ZeroOutputs();
    } else {
      changed = control.Tick(Seconds(now.time_since_epoch()));
    }
    if (changed || force) {
      outputs.PublishSetpoints(control, &log);
      outputs.PublishDone(joint_stamp);
      if (control.output_state() == core::SetpointState::kZero) {
        ++counters.zero_setpoints_published;
      }
    }
    if (changed && control.output_state() == core::SetpointState::kZero) {
      log.Line(LogKey::kSetpoints, "no fresh joint state for %.1f ms: setpoints zero",
               1e3 * Seconds(now - last_joint_arrival));
    }
  }

  void PublishStatus() {
    ServeStatus::Latest latest;
    latest.received = joint_received;
    latest.stamp = joint_stamp;
    latest.t = joint_t;
    latest.stale_after = config.estimator.stale_after;
    status.Publish(counters, latest, inputs, cycle.inputs(), cycle.output(), control, &offsets,
                   &log);
    ++counters.status_published;
  }

  void PublishDiagnostics(SteadyTime now) {
    ServeDiagnostics::Latest latest;
    latest.received = joint_received;
    latest.t = joint_t;
    latest.stale_after = config.estimator.stale_after;
    latest.wall = Seconds(now.time_since_epoch());
    // The array's stamp is the system clock, as a ROS 2 node stamps its diagnostics.
    const auto system = std::chrono::duration_cast<std::chrono::nanoseconds>(
                            std::chrono::system_clock::now().time_since_epoch())
                            .count();
    latest.stamp_sec = static_cast<std::int32_t>(system / 1000000000);
    latest.stamp_nanosec = static_cast<std::uint32_t>(system % 1000000000);
    diagnostics->Publish(counters, latest, inputs, cycle.inputs(), cycle, control, &log);
    ++counters.diagnostics_published;
  }

  void Spin(std::chrono::nanoseconds timeout) {
    (void)waitset.Wait(static_cast<dds_duration_t>(timeout.count()));
    (void)TakeInputs();
    commands.Poll(&log);
    const SteadyTime now = log.now();
    GuardSetpoints(now, false);
    CheckStale(now);
    if (now >= next_status) {
      PublishStatus();
      if (counters.inputs_stale) {
        GuardSetpoints(now, true);  // keep commanding them while stale
      }
      next_status += status_period;
      if (next_status < now) {
        next_status = now + status_period;
      }
    }
    if (diagnostics && now >= next_diagnostics) {
      PublishDiagnostics(now);
      next_diagnostics += diagnostics_period;
      if (next_diagnostics <= now) {  // late (or the first report): one period from now
        next_diagnostics = now + diagnostics_period;
      }
    }
  }
};

Service::Service(const Config& config, const core::Model& model, std::FILE* log, Clock clock)
    : impl_(std::make_unique<Impl>(config, model, log, std::move(clock),
                                   MakeControllerSetup(config, model, LimbSpecs(config)))) {}

Service::~Service() = default;

void Service::Spin(std::chrono::nanoseconds timeout) { impl_->Spin(timeout); }

void Service::Run(const std::atomic<bool>& stop) {
  const auto timeout = std::chrono::duration_cast<std::chrono::nanoseconds>(
      std::chrono::duration<double>(0.5 * impl_->period));
  if (impl_->config.dds.cycle == DdsCycle::kListener) {
    impl_->RunWithListener(stop, timeout);
    return;
  }
  while (!stop.load(std::memory_order_relaxed)) {
    Spin(timeout);
  }
}

const ServiceCounters& Service::counters() const { return impl_->counters; }

const Topics& Service::topics() const { return impl_->topics; }

std::span<const double> Service::setpoints(std::size_t index) const {
  return impl_->outputs.setpoints(index);
}

const std::string& Service::mode(std::size_t index) const {
  static const std::string kModes[] = {"off", "torque", "impedance"};
  return kModes[static_cast<int>(impl_->control.mode(index))];
}

const core::ControlCycle& Service::control() const { return impl_->control; }

const std::string& Service::controller_unavailable(std::size_t index) const {
  return impl_->control.unavailable(index);
}

bool Service::offset_tracking() const { return impl_->offsets.enabled(); }

std::filesystem::path Service::SaveOffsets() { return impl_->offsets.Save(); }

std::vector<core::Vec6> Service::offsets() const { return impl_->offsets.offsets(); }

}  // namespace wbe::service::dds
