#include "service/dds/dds.hpp"

#include "service/dds/security.hpp"

#include <cmath>
#include <limits>
#include <memory>

namespace wbe::service::dds {

namespace {

struct QosDeleter {
  void operator()(dds_qos_t* qos) const { dds_delete_qos(qos); }
};
using QosPtr = std::unique_ptr<dds_qos_t, QosDeleter>;

dds_duration_t Nanoseconds(double seconds) {
  return static_cast<dds_duration_t>(std::llround(seconds * 1e9));
}

QosPtr MakeQos(const QosSpec& spec) {
  QosPtr qos(dds_create_qos());
  if (!qos) {
    throw DdsError("dds_create_qos failed");
  }
  dds_qset_reliability(qos.get(), spec.reliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT,
                       DDS_MSECS(100));
  dds_qset_history(qos.get(), DDS_HISTORY_KEEP_LAST, spec.depth);
  dds_qset_durability(qos.get(),
                      spec.transient_local ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  if (spec.deadline > 0.0) {
    dds_qset_deadline(qos.get(), Nanoseconds(spec.deadline));
  }
  dds_qset_liveliness(qos.get(), DDS_LIVELINESS_AUTOMATIC,
                      spec.liveliness_lease > 0.0 ? Nanoseconds(spec.liveliness_lease)
                                                  : DDS_INFINITY);
  const dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(qos.get(), 1, &xcdr1);
  return qos;
}

}  // namespace

std::string_view Retcode(dds_return_t code) { return dds_strretcode(code); }

Participant::Participant(int domain_id, const std::filesystem::path& security_dir)
    : domain_id_(domain_id) {
  if (domain_id < 0 || domain_id > 232) {
    throw DdsError("DDS domain id " + std::to_string(domain_id) + " is outside 0..232");
  }
  QosPtr qos;
  if (!security_dir.empty()) {
    const SecurityFiles files = CheckSecurityDir(security_dir);  // names a bad file
    qos.reset(dds_create_qos());
    if (!qos) {
      throw DdsError("dds_create_qos failed");
    }
    SetSecurityQos(qos.get(), files);
  }
  handle_ = dds_create_participant(static_cast<dds_domainid_t>(domain_id), qos.get(), nullptr);
  if (handle_ < 0) {
    const dds_return_t rc = handle_;
    handle_ = 0;
    throw DdsError("cannot create a DDS participant on domain " + std::to_string(domain_id) +
                   (security_dir.empty() ? std::string()
                                         : " with the identity in " + security_dir.string()) +
                   ": " + std::string(Retcode(rc)) +
                   " (check CYCLONEDDS_URI; for loopback use config/cyclonedds-loopback.xml)");
  }
}

Participant::~Participant() { detail::DeleteEntity(handle_); }

Participant& Participant::operator=(Participant&& other) noexcept {
  if (this != &other) {
    detail::DeleteEntity(handle_);
    handle_ = std::exchange(other.handle_, 0);
    domain_id_ = other.domain_id_;
  }
  return *this;
}

namespace detail {

void DeleteEntity(dds_entity_t handle) noexcept {
  if (handle > 0) {
    (void)dds_delete(handle);
  }
}

dds_entity_t CreateEndpoint(const Participant& participant, const dds_topic_descriptor_t* desc,
                            const std::string& name, const QosSpec& qos, bool writer,
                            dds_entity_t* topic) {
  const std::string what = std::string(writer ? "writer" : "reader") + " on topic '" + name +
                           "' (type " + desc->m_typename + ", domain " +
                           std::to_string(participant.domain_id()) + ")";
  if (qos.depth < 1) {
    throw DdsError("cannot create a " + what + ": history depth " + std::to_string(qos.depth) +
                   " < 1");
  }
  const QosPtr q = MakeQos(qos);
  // Topics are owned by the participant: creating the same topic twice returns the same
  // entity's clone, deleted with the participant.
  *topic = dds_create_topic(participant.handle(), desc, name.c_str(), nullptr, nullptr);
  if (*topic < 0) {
    throw DdsError("cannot create the topic of a " + what + ": " + std::string(Retcode(*topic)));
  }
  const dds_entity_t endpoint = writer ? dds_create_writer(participant.handle(), *topic, q.get(), nullptr)
                                       : dds_create_reader(participant.handle(), *topic, q.get(), nullptr);
  if (endpoint < 0) {
    throw DdsError("cannot create a " + what + ": " + std::string(Retcode(endpoint)));
  }
  if (!writer) {
    // Status changes are polled (deadline, liveliness); DATA_AVAILABLE wakes the wait set.
    (void)dds_set_status_mask(endpoint, DDS_DATA_AVAILABLE_STATUS);
  }
  return endpoint;
}

}  // namespace detail

WaitSet::WaitSet(const Participant& participant) {
  handle_ = dds_create_waitset(participant.handle());
  if (handle_ < 0) {
    throw DdsError("cannot create a DDS wait set: " + std::string(Retcode(handle_)));
  }
  guard_ = dds_create_guardcondition(participant.handle());
  if (guard_ < 0 || dds_waitset_attach(handle_, guard_, guard_) < 0) {
    throw DdsError("cannot create a DDS guard condition");
  }
}

WaitSet::~WaitSet() {
  for (const dds_entity_t c : conditions_) {
    detail::DeleteEntity(c);
  }
  detail::DeleteEntity(guard_);
  detail::DeleteEntity(handle_);
}

void WaitSet::Attach(const Endpoint& reader) {
  const dds_entity_t condition =
      dds_create_readcondition(reader.handle(), DDS_ANY_STATE);
  if (condition < 0) {
    throw DdsError("cannot watch topic '" + reader.topic_name() +
                   "': " + std::string(Retcode(condition)));
  }
  conditions_.push_back(condition);
  const dds_return_t rc = dds_waitset_attach(handle_, condition, reader.handle());
  if (rc < 0) {
    throw DdsError("cannot watch topic '" + reader.topic_name() + "': " + std::string(Retcode(rc)));
  }
}

dds_return_t WaitSet::Wait(dds_duration_t timeout) const noexcept {
  const dds_return_t n = dds_waitset_wait(handle_, nullptr, 0, timeout);
  (void)dds_set_guardcondition(guard_, false);
  return n;
}

void WaitSet::Trigger() const noexcept { (void)dds_set_guardcondition(guard_, true); }

StampParts ToStamp(double t) noexcept {
  if (!std::isfinite(t) || t < static_cast<double>(std::numeric_limits<std::int32_t>::min()) ||
      t >= static_cast<double>(std::numeric_limits<std::int32_t>::max())) {
    return {};
  }
  double sec = std::floor(t);
  double ns = std::round((t - sec) * 1e9);
  if (ns >= 1e9) {
    sec += 1.0;
    ns -= 1e9;
  }
  return {static_cast<std::int32_t>(sec), static_cast<std::uint32_t>(ns)};
}

}  // namespace wbe::service::dds
