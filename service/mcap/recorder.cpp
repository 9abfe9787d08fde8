#include "service/mcap/recorder.hpp"

#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <fnmatch.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <ctime>
#include <thread>

#include "service/dds/serve.hpp"
#include "service/dds/serve_estimate.hpp"
#include "service/dds/types.hpp"
#include "service/mcap/mcap_writer.hpp"
#include "service/mcap/ros2_messages.hpp"

namespace wbe::service::mcap {

namespace {

template <class T>
RecordTopic Topic(const std::string& name, std::string ros_type) {
  return {name, dds::Type<T>::Descriptor(), std::move(ros_type)};
}

std::uint64_t NowNs() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1'000'000'000ULL +
         static_cast<std::uint64_t>(ts.tv_nsec);
}

}  // namespace

std::vector<RecordTopic> WbeTopics(const Config& config, const core::Model& model) {
  namespace msg = dds::msg;
  const dds::Topics t(config.dds, model);
  std::vector<RecordTopic> topics;
  topics.push_back(Topic<msg::JointState>(t.joint_states, "sensor_msgs/msg/JointState"));
  topics.push_back(Topic<msg::Imu>(t.imu, "sensor_msgs/msg/Imu"));
  for (const std::string& ft : t.ft) {
    topics.push_back(Topic<msg::WrenchStamped>(ft, "geometry_msgs/msg/WrenchStamped"));
  }
  topics.push_back(
      Topic<msg::DynamicJointState>(t.joint_accelerations, "control_msgs/msg/DynamicJointState"));
  topics.push_back(Topic<msg::AccelStamped>(t.imu_acceleration, "geometry_msgs/msg/AccelStamped"));
  topics.push_back(Topic<msg::Estimate>(t.estimate, "wbe/msg/Estimate"));
  topics.push_back(Topic<msg::JointState>(t.joint_torques, "sensor_msgs/msg/JointState"));
  for (const LimbConfig& limb : config.limbs) {
    topics.push_back(
        Topic<msg::JointState>(t.ExternalTorques(limb.name), "sensor_msgs/msg/JointState"));
    topics.push_back(
        Topic<msg::Float64MultiArray>(t.Setpoints(limb.name), "std_msgs/msg/Float64MultiArray"));
  }
  if (config.estimator.contacts) {
    for (const ContactConfig& contact : *config.estimator.contacts) {
      topics.push_back(
          Topic<msg::WrenchStamped>(t.Contact(contact.frame), "geometry_msgs/msg/WrenchStamped"));
    }
  }
  // estimator.localisation: per localised sub-model the located wrench and point, as
  // ServeOutputs names them (docs/localisation.md).
  const Config::Estimator::Localisation& loc = config.estimator.localisation;
  if (loc.enabled) {
    for (const core::SubModel& s : model.submodels()) {
      if (std::find(loc.sub_models.begin(), loc.sub_models.end(), s.name) !=
          loc.sub_models.end()) {
        const std::string located = t.prefix + "located/" + s.name;
        topics.push_back(Topic<msg::WrenchStamped>(located, "geometry_msgs/msg/WrenchStamped"));
        topics.push_back(Topic<msg::PointStamped>(located + "/point",
                                                  "geometry_msgs/msg/PointStamped"));
      }
    }
  }
  topics.push_back(Topic<msg::WrenchStamped>(t.ft_offsets, "geometry_msgs/msg/WrenchStamped"));
  topics.push_back(Topic<msg::Header>(t.setpoints_done, "std_msgs/msg/Header"));
  topics.push_back(Topic<msg::EstimatorStatus>(t.status, "wbe/msg/EstimatorStatus"));
  if (config.dds.diagnostics_rate_hz > 0.0) {
    topics.push_back(Topic<msg::DiagnosticArray>(config.dds.diagnostics_topic,
                                                 "diagnostic_msgs/msg/DiagnosticArray"));
  }
  topics.push_back(Topic<msg::Command>(t.command, "wbe/msg/Command"));
  topics.push_back(Topic<msg::CommandReply>(t.command_reply, "wbe/msg/CommandReply"));
  return topics;
}

std::vector<RecordTopic> FilterTopics(std::vector<RecordTopic> topics,
                                      const std::vector<std::string>& patterns) {
  if (patterns.empty()) {
    return topics;
  }
  std::vector<RecordTopic> kept;
  for (RecordTopic& topic : topics) {
    const std::string ros = RosTopicOf(topic.dds_name);
    for (const std::string& pattern : patterns) {
      if (fnmatch(pattern.c_str(), ros.c_str(), 0) == 0 ||
          fnmatch(pattern.c_str(), topic.dds_name.c_str(), 0) == 0) {
        kept.push_back(std::move(topic));
        break;
      }
    }
  }
  return kept;
}

struct Recorder::Impl {
  struct Input {
    dds_entity_t reader = 0;
    std::uint16_t channel = 0;
    std::uint32_t sequence = 0;
    std::string topic;
  };
  explicit Impl(const std::string& path) : writer(path, {}) {}
  ~Impl() {
    for (const Input& in : inputs) {
      dds::detail::DeleteEntity(in.reader);
    }
    dds::detail::DeleteEntity(waitset);
  }
  McapWriter writer;
  std::vector<Input> inputs;
  dds_entity_t waitset = 0;
  std::vector<std::uint8_t> buffer;
  RecordCounts counts;
  std::string error;
};

Recorder::Recorder(const dds::Participant& participant, std::vector<RecordTopic> topics,
                   const std::string& path)
    : impl_(std::make_unique<Impl>(path)) {
  impl_->waitset = dds_create_waitset(participant.handle());
  if (impl_->waitset < 0) {
    throw dds::DdsError("record: cannot create a wait set");
  }
  dds::QosSpec qos;
  qos.reliable = true;
  qos.depth = 1000;
  std::map<std::string, std::uint16_t> schemas;
  for (const RecordTopic& topic : topics) {
    const std::string_view definition = Ros2MessageDefinition(topic.ros_type);
    if (definition.empty()) {
      throw McapError("record: no message definition for " + topic.ros_type + " (topic " +
                      topic.dds_name + ")");
    }
    auto schema = schemas.find(topic.ros_type);
    if (schema == schemas.end()) {
      schema = schemas
                   .emplace(topic.ros_type,
                            impl_->writer.AddSchema(topic.ros_type, "ros2msg", definition))
                   .first;
    }
    Impl::Input in;
    dds_entity_t dds_topic = 0;
    in.reader = dds::detail::CreateEndpoint(participant, topic.descriptor, topic.dds_name, qos,
                                            false, &dds_topic);
    in.topic = topic.dds_name;
    in.channel = impl_->writer.AddChannel(
        schema->second, RosTopicOf(topic.dds_name), "cdr",
        {{"offered_qos_profiles", OfferedQosProfiles(qos.reliable, qos.depth)}});
    (void)dds_set_status_mask(in.reader, DDS_DATA_AVAILABLE_STATUS);
    // The attach argument is the input's index: the wait says which inputs have data.
    (void)dds_waitset_attach(impl_->waitset, in.reader,
                             static_cast<dds_attach_t>(impl_->inputs.size()));
    impl_->inputs.push_back(in);
  }
  impl_->buffer.reserve(64 << 10);
  thread_ = std::thread([this] { Loop(); });
}

Recorder::~Recorder() {
  if (!stopped_) {
    try {
      (void)Stop();
    } catch (const std::exception&) {
      // Stop() is the call that reports.
    }
  }
}

void Recorder::Loop() {
  Impl& m = *impl_;
  // What a wake-up costs is most of a recorder's CPU at 20 k samples/s (a futex hand-over from
  // Cyclone's receive thread per sample, then a pass over every reader): so each pass takes
  // only the inputs the wait set names, in batches, checks the lost and rejected counts ten
  // times a second, and then lets samples gather for kGather before waiting again. The readers'
  // depth (1000) holds far more than a gathering's worth at 1 kHz.
  constexpr std::size_t kBatch = 64;
  constexpr auto kGather = std::chrono::milliseconds(2);
  constexpr auto kCountsEvery = std::chrono::milliseconds(100);
  std::vector<dds_attach_t> triggered(m.inputs.size());
  std::vector<char> visit(m.inputs.size(), 0);
  std::array<ddsi_serdata*, kBatch> samples{};
  std::array<dds_sample_info_t, kBatch> infos{};
  auto next_counts = std::chrono::steady_clock::now();
  // Taken and written until asked to stop; one more pass over every input after that takes
  // what is pending.
  bool last = false;
  while (true) {
    std::fill(visit.begin(), visit.end(), 0);
    if (stop_.load()) {
      last = true;
      std::fill(visit.begin(), visit.end(), 1);
    } else {
      const dds_return_t n = dds_waitset_wait(m.waitset, triggered.data(), triggered.size(),
                                              DDS_MSECS(100));
      for (dds_return_t i = 0; i < n && i < static_cast<dds_return_t>(triggered.size()); ++i) {
        const auto index = static_cast<std::size_t>(triggered[static_cast<std::size_t>(i)]);
        if (index < visit.size()) {
          visit[index] = 1;
        }
      }
    }
    try {
      for (std::size_t r = 0; r < m.inputs.size(); ++r) {
        if (!visit[r]) {
          continue;
        }
        Impl::Input& in = m.inputs[r];
        while (true) {
          const dds_return_t n =
              dds_takecdr(in.reader, samples.data(), kBatch, infos.data(), DDS_ANY_STATE);
          if (n <= 0) {
            break;
          }
          const std::uint64_t now = NowNs();
          for (dds_return_t i = 0; i < n; ++i) {
            ddsi_serdata* sample = samples[static_cast<std::size_t>(i)];
            const dds_sample_info_t& info = infos[static_cast<std::size_t>(i)];
            if (info.valid_data) {
              const std::uint32_t size = ddsi_serdata_size(sample);
              m.buffer.resize(size);
              ddsi_serdata_to_ser(sample, 0, size, m.buffer.data());
              const std::uint64_t source =
                  info.source_timestamp > 0 ? static_cast<std::uint64_t>(info.source_timestamp)
                                            : now;
              m.writer.Write(in.channel, in.sequence++, now, source, m.buffer.data(), size);
              ++m.counts.messages;
              m.counts.bytes += size;
            }
            ddsi_serdata_unref(sample);
          }
          if (static_cast<std::size_t>(n) < kBatch) {
            break;
          }
        }
      }
      messages_.store(m.counts.messages);
      if (last || std::chrono::steady_clock::now() >= next_counts) {
        next_counts = std::chrono::steady_clock::now() + kCountsEvery;
        for (Impl::Input& in : m.inputs) {
          dds_sample_lost_status_t lost{};
          if (dds_get_sample_lost_status(in.reader, &lost) == DDS_RETCODE_OK) {
            m.counts.lost += lost.total_count_change;
          }
          dds_sample_rejected_status_t rejected{};
          if (dds_get_sample_rejected_status(in.reader, &rejected) == DDS_RETCODE_OK) {
            m.counts.lost += rejected.total_count_change;
          }
        }
      }
    } catch (const McapError& e) {
      m.error = e.what();
      return;
    }
    if (last) {
      return;
    }
    std::this_thread::sleep_for(kGather);
  }
}

RecordCounts Recorder::Stop() {
  stopped_ = true;
  stop_.store(true);
  if (thread_.joinable()) {
    thread_.join();
  }
  if (!impl_->error.empty()) {
    throw McapError(impl_->error);
  }
  impl_->writer.Close();
  impl_->counts.file_bytes = impl_->writer.bytes_written();
  return impl_->counts;
}

}  // namespace wbe::service::mcap
