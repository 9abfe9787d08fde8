#pragma once
/// A thin RAII layer over the Cyclone DDS C API (docs/dds.md, "The C++ DDS layer").
///
/// Entities (Participant, Reader<T>, Writer<T>, WaitSet) own their handle and delete it in
/// their destructor; they move but do not copy. T is an idlc-generated C type with a
/// Type<T> specialisation (service/dds/types.hpp) that names its topic descriptor.
///
/// Every reader and writer is created with the XCDR1 data representation only: ROS 2 readers
/// accept the @final types of idl/ros2.idl in XCDR1 and nothing else.
///
/// Setup: constructors throw DdsError naming the domain, the topic and Cyclone's reason.
/// Cycle: Write, Take, Wait and the status getters never allocate in this layer and never
/// throw; they return Cyclone's dds_return_t (negative: an error, see Retcode()).

#include <dds/dds.h>

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace wbe::service::dds {

class DdsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Cyclone's name for a return code ("Timeout", "Bad Parameter", ...).
std::string_view Retcode(dds_return_t code);

/// Maps an idlc-generated type to its topic descriptor; specialised in types.hpp.
template <class T>
struct Type;

/// The QoS of one reader or writer. XCDR1 is always set; everything else is chosen here.
struct QosSpec {
  bool reliable = true;
  int depth = 1;               ///< keep-last history depth, >= 1
  double deadline = 0.0;       ///< [s]; 0 = none
  double liveliness_lease = 0.0;  ///< [s] automatic liveliness lease; 0 = infinite
  bool transient_local = false;   ///< late joiners get the last `depth` samples
};

/// A participant on one domain. Setup: throws DdsError naming the domain and the reason.
/// `security_dir` non-empty: a secured participant with that directory's identity
/// (service/dds/security.hpp, docs/security.md; SecurityError names a bad file).
class Participant {
 public:
  explicit Participant(int domain_id, const std::filesystem::path& security_dir = {});
  ~Participant();
  Participant(Participant&& other) noexcept
      : handle_(std::exchange(other.handle_, 0)), domain_id_(other.domain_id_) {}
  Participant& operator=(Participant&& other) noexcept;
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;
  [[nodiscard]] dds_entity_t handle() const { return handle_; }
  [[nodiscard]] int domain_id() const { return domain_id_; }

 private:
  dds_entity_t handle_ = 0;
  int domain_id_ = 0;
};

namespace detail {
/// Setup: finds or creates topic `name` of `descriptor` and a reader or writer on it.
/// Throws DdsError naming the topic, its type and the reason.
dds_entity_t CreateEndpoint(const Participant& participant, const dds_topic_descriptor_t* desc,
                            const std::string& name, const QosSpec& qos, bool writer,
                            dds_entity_t* topic);
/// Deletes an entity handle if it is valid (never throws).
void DeleteEntity(dds_entity_t handle) noexcept;
}  // namespace detail

/// Base of Reader and Writer: owns the endpoint (the topic is owned by the participant).
class Endpoint {
 public:
  Endpoint() = default;
  ~Endpoint() { detail::DeleteEntity(handle_); }
  Endpoint(Endpoint&& other) noexcept
      : handle_(std::exchange(other.handle_, 0)), topic_name_(std::move(other.topic_name_)) {}
  Endpoint& operator=(Endpoint&& other) noexcept {
    if (this != &other) {
      detail::DeleteEntity(handle_);
      handle_ = std::exchange(other.handle_, 0);
      topic_name_ = std::move(other.topic_name_);
    }
    return *this;
  }
  Endpoint(const Endpoint&) = delete;
  Endpoint& operator=(const Endpoint&) = delete;
  [[nodiscard]] dds_entity_t handle() const { return handle_; }
  [[nodiscard]] const std::string& topic_name() const { return topic_name_; }

 protected:
  Endpoint(dds_entity_t handle, std::string topic_name)
      : handle_(handle), topic_name_(std::move(topic_name)) {}
  dds_entity_t handle_ = 0;
  std::string topic_name_;
};

/// A writer of T on one topic.
template <class T>
class Writer : public Endpoint {
 public:
  Writer() = default;
  /// Setup: throws DdsError.
  Writer(const Participant& participant, const std::string& topic_name, const QosSpec& qos)
      : Endpoint(detail::CreateEndpoint(participant, Type<T>::Descriptor(), topic_name, qos,
                                        /*writer=*/true, &topic_),
                 topic_name) {}
  /// Cycle: publishes `sample` (its sequences may point at caller-owned buffers).
  dds_return_t Write(const T& sample) const noexcept { return dds_write(handle_, &sample); }
  /// Cycle: the number of matched readers, or a negative return code.
  [[nodiscard]] int matched() const noexcept {
    dds_publication_matched_status_t status{};
    const dds_return_t rc = dds_get_publication_matched_status(handle_, &status);
    return rc < 0 ? rc : static_cast<int>(status.current_count);
  }

 private:
  dds_entity_t topic_ = 0;
};

/// An owned, zero-initialised sample of T whose contents Cyclone may (re)allocate on take;
/// freed with dds_sample_free. Setup to create; reuse it across takes.
template <class T>
class Sample {
 public:
  Sample() : value_{} {}
  ~Sample() { dds_sample_free(&value_, Type<T>::Descriptor(), DDS_FREE_CONTENTS); }
  Sample(const Sample&) = delete;
  Sample& operator=(const Sample&) = delete;
  T& operator*() { return value_; }
  const T& operator*() const { return value_; }
  T* operator->() { return &value_; }
  const T* operator->() const { return &value_; }
  T* get() { return &value_; }

 private:
  T value_;
};

/// A reader of T on one topic.
template <class T>
class Reader : public Endpoint {
 public:
  Reader() = default;
  /// Setup: throws DdsError.
  Reader(const Participant& participant, const std::string& topic_name, const QosSpec& qos)
      : Endpoint(detail::CreateEndpoint(participant, Type<T>::Descriptor(), topic_name, qos,
                                        /*writer=*/false, &topic_),
                 topic_name) {}
  /// Cycle: takes the oldest valid sample into `sample` (reusing its buffers). Returns 1 when
  /// one was taken, 0 when none is waiting, < 0 on error. Invalid samples (instance-state
  /// changes without data) are skipped.
  dds_return_t Take(Sample<T>* sample, dds_sample_info_t* info) const noexcept {
    for (;;) {
      void* buffer[1] = {sample->get()};
      const dds_return_t n = dds_take(handle_, buffer, info, 1, 1);
      if (n <= 0 || info->valid_data) {
        return n;
      }
    }
  }
  /// Cycle: the total number of requested-deadline-missed events so far (or < 0 on error).
  [[nodiscard]] std::int64_t deadline_missed() const noexcept {
    dds_requested_deadline_missed_status_t status{};
    const dds_return_t rc = dds_get_requested_deadline_missed_status(handle_, &status);
    return rc < 0 ? rc : static_cast<std::int64_t>(status.total_count);
  }
  /// Cycle: the number of matched writers that are alive, or < 0 on error.
  [[nodiscard]] int alive_writers() const noexcept {
    dds_liveliness_changed_status_t status{};
    const dds_return_t rc = dds_get_liveliness_changed_status(handle_, &status);
    return rc < 0 ? rc : static_cast<int>(status.alive_count);
  }
  /// Cycle: the number of matched writers, or < 0 on error.
  [[nodiscard]] int matched() const noexcept {
    dds_subscription_matched_status_t status{};
    const dds_return_t rc = dds_get_subscription_matched_status(handle_, &status);
    return rc < 0 ? rc : static_cast<int>(status.current_count);
  }

 private:
  dds_entity_t topic_ = 0;
};

/// A wait set that wakes when any attached reader has data (or Trigger() is called, e.g. from
/// a signal handler's flag watcher).
class WaitSet {
 public:
  /// Setup: throws DdsError.
  explicit WaitSet(const Participant& participant);
  ~WaitSet();
  WaitSet(const WaitSet&) = delete;
  WaitSet& operator=(const WaitSet&) = delete;
  /// Setup: wake on DATA_AVAILABLE of this reader. Throws DdsError naming the topic.
  void Attach(const Endpoint& reader);
  /// Cycle: blocks up to `timeout` [ns]; returns the number of triggered entities (0 on
  /// timeout) or < 0 on error.
  dds_return_t Wait(dds_duration_t timeout) const noexcept;
  /// Cycle, async-signal-safe enough for a flag watcher: wakes a Wait.
  void Trigger() const noexcept;

 private:
  dds_entity_t handle_ = 0;
  dds_entity_t guard_ = 0;
  std::vector<dds_entity_t> conditions_;
};

/// Seconds since the epoch <-> builtin_interfaces/Time (sec, nanosec).
struct StampParts {
  std::int32_t sec = 0;
  std::uint32_t nanosec = 0;
};
/// Cycle: t [s] -> (sec, nanosec), nanosec in [0, 1e9). Non-finite or out of int32 range: 0.
StampParts ToStamp(double t) noexcept;
/// Cycle: (sec, nanosec) -> t [s].
inline double FromStamp(std::int32_t sec, std::uint32_t nanosec) noexcept {
  return static_cast<double>(sec) + 1e-9 * static_cast<double>(nanosec);
}

}  // namespace wbe::service::dds
