#include "service/replay_mcap.hpp"

#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>

#include "service/dds/messages.hpp"
#include "service/dds/serve.hpp"
#include "service/mcap/cdr.hpp"
#include "service/mcap/mcap_format.hpp"
#include "service/mcap/mcap_reader.hpp"
#include "service/mcap/mcap_writer.hpp"
#include "service/mcap/ros2_messages.hpp"
#include "service/replay_output.hpp"
#include "service/replay_setup.hpp"
#include "service/signals.hpp"
#include "wbe/core/cycle.hpp"

namespace wbe::service {

namespace {

namespace fs = std::filesystem;
using dds::StampParts;

constexpr std::string_view kJointStateType = "sensor_msgs/msg/JointState";
constexpr std::string_view kImuType = "sensor_msgs/msg/Imu";
constexpr std::string_view kWrenchType = "geometry_msgs/msg/WrenchStamped";
/// Messages are put in stamp order within this window of stamps (topics logged out of order
/// by up to this much still pair exactly).
constexpr std::int64_t kReorderWindowNs = 1'000'000'000;
/// Dropped messages reported one by one per topic before only counting.
constexpr int kReportedDrops = 5;

bool EndsWith(const std::string& s, std::string_view tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

/// The MCAP files of a bag: the file itself, or a rosbag2 directory's, from metadata.yaml.
std::vector<std::string> BagFiles(const std::string& input) {
  if (!fs::is_directory(input)) {
    return {input};
  }
  const fs::path metadata = fs::path(input) / "metadata.yaml";
  YAML::Node root;
  try {
    root = YAML::LoadFile(metadata.string());
  } catch (const YAML::Exception& e) {
    throw ReplayError(metadata.string() + ": " + e.what());
  }
  const YAML::Node info = root["rosbag2_bagfile_information"];
  if (!info || !info.IsMap()) {
    throw ReplayError(metadata.string() + ": no rosbag2_bagfile_information: not a rosbag2 bag");
  }
  const YAML::Node storage = info["storage_identifier"];
  if (storage && storage.IsScalar() && storage.as<std::string>() != "mcap") {
    throw ReplayError(metadata.string() + ": storage_identifier '" + storage.as<std::string>() +
                      "': only mcap bags are read (convert with `ros2 bag convert`)");
  }
  const YAML::Node paths = info["relative_file_paths"];
  if (!paths || !paths.IsSequence() || paths.size() == 0) {
    throw ReplayError(metadata.string() + ": relative_file_paths lists no file");
  }
  std::vector<std::string> files;
  for (const YAML::Node& p : paths) {
    files.push_back((fs::path(input) / p.as<std::string>()).string());
  }
  return files;
}

/// One bag message waiting for its turn in stamp order.
struct Pending {
  std::int64_t stamp_ns = 0;
  int rank = 0;             ///< at one stamp: sensors (0) before the joint state (1)
  std::uint64_t order = 0;  ///< file order, last key
  int source = 0;           ///< kJoint, kImu, or an F/T sensor index
  std::vector<std::uint8_t> bytes;
};
constexpr int kJoint = -1;
constexpr int kImu = -2;

bool Before(const Pending& a, const Pending& b) {
  if (a.stamp_ns != b.stamp_ns) {
    return a.stamp_ns < b.stamp_ns;
  }
  return a.rank != b.rank ? a.rank < b.rank : a.order < b.order;
}

/// The estimate topics of `wbe serve`, into an MCAP (the --output .mcap case).
class McapEstimateOutput {
 public:
  McapEstimateOutput(const std::string& path, const Config& config, const core::Model& model,
                     const core::EstimationCycle& cycle)
      : writer_(path, {}) {
    const dds::Topics topics(config.dds, model);
    const std::string qos = mcap::OfferedQosProfiles(
        config.dds.reliability == DdsReliability::kReliable, config.dds.history_depth);
    const std::uint16_t js = writer_.AddSchema(kJointStateType, "ros2msg",
                                               mcap::Ros2MessageDefinition(kJointStateType));
    const std::uint16_t ws =
        writer_.AddSchema(kWrenchType, "ros2msg", mcap::Ros2MessageDefinition(kWrenchType));
    const std::map<std::string, std::string> metadata = {{"offered_qos_profiles", qos}};
    for (const LimbConfig& limb : config.limbs) {
      limb_joints_.push_back(LimbJointIndices(limb, model));
      limbs_.push_back(std::make_unique<dds::JointStateBuilder>(limb.joints, false, false, true));
      limb_channels_.push_back(writer_.AddChannel(
          js, mcap::RosTopicOf(topics.ExternalTorques(limb.name)), "cdr", metadata));
    }
    std::vector<std::string> names;
    for (const core::Joint& j : model.joints()) {
      names.push_back(j.name);
    }
    torques_ = std::make_unique<dds::JointStateBuilder>(names, false, false, true);
    torque_channel_ =
        writer_.AddChannel(js, mcap::RosTopicOf(topics.joint_torques), "cdr", metadata);
    for (const core::Contact& contact : cycle.estimator().contacts()) {
      const std::string& frame = model.frames()[contact.frame].name;
      contacts_.push_back(std::make_unique<dds::WrenchStampedBuilder>(frame));
      contact_channels_.push_back(
          writer_.AddChannel(ws, mcap::RosTopicOf(topics.Contact(frame)), "cdr", metadata));
    }
    bytes_.reserve(4096);
  }

  void Write(StampParts stamp, std::uint64_t time_ns, const core::EstimatorOutput& out) {
    for (std::size_t l = 0; l < limbs_.size(); ++l) {
      const std::span<double> effort = limbs_[l]->effort();
      for (std::size_t i = 0; i < effort.size(); ++i) {
        effort[i] = out.external_joint_torques[limb_joints_[l][i]];
      }
      limbs_[l]->SetStamp(stamp);
      Put(limb_channels_[l], time_ns, limbs_[l]->message());
    }
    const std::span<double> torque = torques_->effort();
    for (std::size_t j = 0; j < torque.size(); ++j) {
      torque[j] = out.joint_torques[static_cast<Eigen::Index>(j)];
    }
    torques_->SetStamp(stamp);
    Put(torque_channel_, time_ns, torques_->message());
    for (std::size_t k = 0; k < contacts_.size() && k < out.contact_wrenches.size(); ++k) {
      contacts_[k]->Set(stamp, out.contact_wrenches[k]);
      Put(contact_channels_[k], time_ns, contacts_[k]->message());
    }
    ++sequence_;
  }

  void Close() { writer_.Close(); }

 private:
  template <typename M>
  void Put(std::uint16_t channel, std::uint64_t time_ns, const M& message) {
    mcap::EncodeCdr(message, &bytes_);
    writer_.Write(channel, sequence_, time_ns, time_ns, bytes_.data(), bytes_.size());
  }
  mcap::McapWriter writer_;
  std::vector<std::vector<int>> limb_joints_;
  std::vector<std::unique_ptr<dds::JointStateBuilder>> limbs_;
  std::vector<std::uint16_t> limb_channels_;
  std::unique_ptr<dds::JointStateBuilder> torques_;
  std::uint16_t torque_channel_ = 0;
  std::vector<std::unique_ptr<dds::WrenchStampedBuilder>> contacts_;
  std::vector<std::uint16_t> contact_channels_;
  std::vector<std::uint8_t> bytes_;
  std::uint32_t sequence_ = 0;
};

/// The run: bag channels -> inputs, stamp order, serve's checks, the cycle, the output.
class McapReplay {
 public:
  McapReplay(const ReplayOptions& options, std::ostream& err)
      : options_(options), err_(err), setup_(SetupReplay(options)), model_(*setup_.model) {
    const Config& config = setup_.config;
    for (const std::string& note : setup_.notes) {
      if (note.find("is not used by replay") == std::string::npos) {  // the IMU frame is
        err_ << "wbe replay: note: " << note << '\n';
      }
    }
    // As `wbe serve`: the IMU reading describes the configured IMU frame.
    core::EstimatorOptions estimator_options = setup_.estimator_options;
    imu_frame_ = config.estimator.imu_frame.empty() ? model_.base_link()
                                                    : config.estimator.imu_frame;
    estimator_options.imu_frame =
        config.estimator.imu_frame.empty() ? core::kNone : model_.FrameIndexOf(imu_frame_);
    try {
      cycle_ = std::make_unique<core::EstimationCycle>(model_, estimator_options);
    } catch (const core::EstimatorError& e) {
      throw ReplayError(config.estimator.contacts_where.Describe() + ": " + e.what());
    }
    joint_parser_ = std::make_unique<dds::JointStateParser>(
        model_, config.estimator.derivatives == core::DerivativeSource::kInput);
    for (std::size_t s = 0; s < model_.sensors().size(); ++s) {
      ft_parsers_.emplace_back(model_, static_cast<core::SensorIndex>(s));
    }
    ft_stamp_.assign(model_.sensors().size(), dds::kNoStamp);
    ft_received_.assign(model_.sensors().size(), false);
    const dds::Topics topics(config.dds, model_);
    joint_topic_ = mcap::RosTopicOf(topics.joint_states);
    imu_topic_ = mcap::RosTopicOf(topics.imu);
    for (const std::string& ft : topics.ft) {
      ft_topics_.push_back(mcap::RosTopicOf(ft));
    }
    input_prefix_ = mcap::RosTopicOf(config.dds.input_prefix);
    if (EndsWith(options_.output, ".mcap")) {
      mcap_out_ = std::make_unique<McapEstimateOutput>(options_.output, config, model_, *cycle_);
    } else if (options_.output != "-") {
      file_.open(options_.output, std::ios::binary | std::ios::trunc);
      if (!file_) {
        throw ReplayError("--output: cannot create '" + options_.output + "'");
      }
    }
    text_.reserve(8192);
  }

  ReplaySummary Run() {
    const auto start = std::chrono::steady_clock::now();
    const EstimateWriter writer(model_);
    writer_ = &writer;
    for (const std::string& file : BagFiles(options_.input)) {
      ReadFile(file);
      if (summary_.stop_signal != 0) {
        break;
      }
    }
    while (!queue_.empty() && summary_.stop_signal == 0) {
      Release();
    }
    if (mcap_out_) {
      mcap_out_->Close();
    }
    out().flush();
    if (!out()) {
      throw ReplayError("cannot write the output");
    }
    for (const auto& [topic, count] : dropped_) {
      err_ << "wbe replay: " << topic << ": " << count << " message" << (count == 1 ? "" : "s")
           << " dropped by the input checks\n";
    }
    if (summary_.lines == 0) {
      err_ << "wbe replay: note: no joint-state message on " << joint_topic_ << '\n';
    }
    summary_.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return summary_;
  }

  [[nodiscard]] bool bag_problems() const { return bag_problems_; }

 private:
  std::ostream& out() { return options_.output == "-" ? std::cout : file_; }

  /// Which input a channel feeds (or none), after checking its type and encoding.
  std::optional<int> SourceOf(const std::string& file, const mcap::Channel& channel,
                              const mcap::McapReader& reader) {
    int source = 0;
    std::string_view type;
    if (channel.topic == joint_topic_) {
      source = kJoint;
      type = kJointStateType;
    } else if (channel.topic == imu_topic_) {
      source = kImu;
      type = kImuType;
    } else {
      bool found = false;
      for (std::size_t s = 0; s < ft_topics_.size(); ++s) {
        if (channel.topic == ft_topics_[s]) {
          source = static_cast<int>(s);
          type = kWrenchType;
          found = true;
        }
      }
      if (!found) {
        return std::nullopt;
      }
    }
    const auto schema = reader.schemas().find(channel.schema_id);
    const std::string schema_name =
        schema == reader.schemas().end() ? std::string("(none)") : schema->second.name;
    if (schema_name != type) {
      throw ReplayError(file + ": topic " + channel.topic + " has type '" + schema_name +
                        "', expected " + std::string(type));
    }
    if (channel.message_encoding != "cdr") {
      throw ReplayError(file + ": topic " + channel.topic + " has message encoding '" +
                        channel.message_encoding + "', expected cdr");
    }
    if (schema->second.encoding != "ros2msg" && schema->second.encoding != "ros2idl") {
      throw ReplayError(file + ": topic " + channel.topic + " has schema encoding '" +
                        schema->second.encoding + "', expected ros2msg or ros2idl");
    }
    return source;
  }

  void ReadFile(const std::string& file) {
    mcap::McapReader reader(file);
    if (reader.profile() != "ros2") {
      err_ << "wbe replay: note: " << file << ": profile '" << reader.profile()
           << "', not ros2: reading its cdr channels anyway\n";
    }
    std::map<std::uint16_t, std::optional<int>> sources;
    bool seen_joint = false;
    bool seen_imu = false;
    std::vector<char> seen_ft(ft_topics_.size(), 0);
    const mcap::ScanReport report =
        reader.Scan([&](const mcap::Channel& channel, const mcap::Message& m) {
          auto it = sources.find(channel.id);
          if (it == sources.end()) {
            const std::optional<int> source = SourceOf(file, channel, reader);
            it = sources.emplace(channel.id, source).first;
            if (!source && channel.topic.rfind(input_prefix_, 0) == 0) {
              err_ << "wbe replay: note: " << file << ": topic " << channel.topic
                   << " is not an input of the configuration: ignored\n";
            }
          }
          if (!it->second) {
            return true;
          }
          const int source = *it->second;
          seen_joint = seen_joint || source == kJoint;
          seen_imu = seen_imu || source == kImu;
          if (source >= 0) {
            seen_ft[static_cast<std::size_t>(source)] = 1;
          }
          Push(source, m.data, m.size);
          if (StopRequested()) {
            summary_.stop_signal = StopSignal();
            return false;
          }
          return true;
        });
    for (const std::string& problem : report.problems) {
      err_ << "wbe replay: " << problem << '\n';
      bag_problems_ = true;
    }
    if (!report.problems.empty()) {
      err_ << "wbe replay: " << file << ": " << report.messages
           << " messages read up to byte " << report.valid_bytes << "; see above for the rest\n";
    }
    if (!seen_joint) {
      throw ReplayError(file + ": no message on " + joint_topic_ + " (" +
                        std::string(kJointStateType) + "); topics in the bag: " +
                        TopicList(reader));
    }
    if (!seen_imu) {
      err_ << "wbe replay: note: " << file << ": no message on " << imu_topic_
           << ": every estimate is withheld (no IMU)\n";
    }
    for (std::size_t s = 0; s < seen_ft.size(); ++s) {
      if (seen_ft[s] == 0) {
        err_ << "wbe replay: note: " << file << ": no message on " << ft_topics_[s]
             << ": sensor " << model_.sensors()[s].name << " is stale throughout\n";
      }
    }
  }

  static std::string TopicList(const mcap::McapReader& reader) {
    std::string list;
    for (const auto& [id, channel] : reader.channels()) {
      list += (list.empty() ? "" : ", ") + channel.topic;
    }
    return list.empty() ? "(none)" : list;
  }

  void Push(int source, const std::uint8_t* data, std::size_t size) {
    Pending p;
    mcap::CdrReader r(data, size);
    const std::int32_t sec = r.I32();
    const std::uint32_t nsec = r.U32();
    p.stamp_ns = r.failed() ? (queue_.empty() ? 0 : queue_.back().stamp_ns)
                            : std::int64_t{sec} * 1'000'000'000 + nsec;
    p.rank = source == kJoint ? 1 : 0;
    p.order = order_++;
    p.source = source;
    p.bytes.assign(data, data + size);
    auto at = queue_.end();
    while (at != queue_.begin() && Before(p, *(at - 1))) {
      --at;
    }
    queue_.insert(at, std::move(p));
    while (!queue_.empty() && queue_.back().stamp_ns - queue_.front().stamp_ns > kReorderWindowNs) {
      Release();
    }
  }

  void Drop(const std::string& topic, const std::string& why) {
    const int n = ++dropped_[topic];
    if (n <= kReportedDrops) {
      err_ << "wbe replay: " << topic << ": dropped a message: " << why
           << (n == kReportedDrops ? " (further drops on this topic are only counted)" : "")
           << '\n';
    }
  }

  void Release() {
    const Pending& p = queue_.front();
    if (p.source == kImu) {
      if (!imu_decoder_.Decode(p.bytes.data(), p.bytes.size())) {
        Drop(imu_topic_, "malformed CDR");
      } else {
        const dds::msg::Imu& m = imu_decoder_.message();
        const dds::InputFault fault =
            dds::ParseImu(m, imu_received_ ? imu_stamp_ : dds::kNoStamp, imu_frame_, &acc_, &gyro_);
        if (fault != dds::InputFault::kNone) {
          Drop(imu_topic_, std::string(dds::ToString(fault)));
        } else {
          imu_stamp_ = dds::PartsOf(m.header);
          imu_received_ = true;
          cycle_->inputs().PushImu(dds::SecondsOf(m.header), acc_, gyro_, nullptr);
        }
      }
    } else if (p.source >= 0) {
      const auto s = static_cast<std::size_t>(p.source);
      if (!wrench_decoder_.Decode(p.bytes.data(), p.bytes.size())) {
        Drop(ft_topics_[s], "malformed CDR");
      } else {
        const dds::msg::WrenchStamped& m = wrench_decoder_.message();
        const dds::InputFault fault =
            ft_parsers_[s].Parse(m, ft_received_[s] ? ft_stamp_[s] : dds::kNoStamp, &wrench_);
        if (fault != dds::InputFault::kNone) {
          Drop(ft_topics_[s], std::string(dds::ToString(fault)));
        } else {
          ft_stamp_[s] = dds::PartsOf(m.header);
          ft_received_[s] = true;
          cycle_->inputs().PushFt(static_cast<core::SensorIndex>(s), dds::SecondsOf(m.header),
                                  wrench_);
        }
      }
    } else {
      Joint(p);
    }
    queue_.pop_front();
  }

  /// One joint-state message: one output line.
  void Joint(const Pending& p) {
    ++summary_.lines;
    text_.clear();
    const double t_guess = static_cast<double>(p.stamp_ns) * 1e-9;
    if (!joint_decoder_.Decode(p.bytes.data(), p.bytes.size())) {
      Reject(false, t_guess, joint_topic_ + ": malformed CDR");
      return;
    }
    const dds::msg::JointState& m = joint_decoder_.message();
    core::EstimatorInput& in = cycle_->joint_input();
    bool has_velocity = false;
    const dds::InputFault fault = joint_parser_->Parse(
        m, joint_received_ ? joint_stamp_ : dds::kNoStamp, &in.q, &in.dq, &has_velocity);
    const double t = dds::SecondsOf(m.header);
    if (fault != dds::InputFault::kNone) {
      Reject(true, t, joint_topic_ + ": " + std::string(dds::ToString(fault)));
      return;
    }
    joint_stamp_ = dds::PartsOf(m.header);
    joint_received_ = true;
    const core::Status status = cycle_->Run(t, false);
    if (status != core::Status::kOk) {
      Reject(true, t, "estimator: " + std::string(core::ToString(status)));
      return;
    }
    if (mcap_out_) {
      mcap_out_->Write(joint_stamp_, static_cast<std::uint64_t>(p.stamp_ns), cycle_->output());
      if (!cycle_->valid()) {
        ++summary_.flagged;
      }
      return;
    }
    if (writer_->AppendEstimate(t, cycle_->output(), &text_)) {
      ++summary_.flagged;
    }
    text_ += '\n';
    out().write(text_.data(), static_cast<std::streamsize>(text_.size()));
  }

  void Reject(bool has_t, double t, const std::string& reason) {
    ++summary_.rejected;
    if (summary_.rejected <= 20) {
      err_ << "wbe replay: joint state " << summary_.lines << " (t=" << t << "): " << reason
           << '\n';
    }
    if (!mcap_out_) {
      EstimateWriter::AppendError(has_t, t, reason, &text_);
      text_ += '\n';
      out().write(text_.data(), static_cast<std::streamsize>(text_.size()));
    }
  }

  const ReplayOptions& options_;
  std::ostream& err_;
  ReplaySetup setup_;
  const core::Model& model_;
  std::string imu_frame_;
  std::unique_ptr<core::EstimationCycle> cycle_;
  std::unique_ptr<dds::JointStateParser> joint_parser_;
  std::vector<dds::WrenchParser> ft_parsers_;
  std::string joint_topic_, imu_topic_, input_prefix_;
  std::vector<std::string> ft_topics_;
  std::unique_ptr<McapEstimateOutput> mcap_out_;
  std::ofstream file_;
  const EstimateWriter* writer_ = nullptr;
  std::deque<Pending> queue_;
  std::uint64_t order_ = 0;
  mcap::JointStateDecoder joint_decoder_;
  mcap::ImuDecoder imu_decoder_;
  mcap::WrenchStampedDecoder wrench_decoder_;
  bool imu_received_ = false;
  StampParts imu_stamp_ = dds::kNoStamp;
  core::Vec3 acc_ = core::Vec3::Zero(), gyro_ = core::Vec3::Zero();
  std::vector<StampParts> ft_stamp_;
  std::vector<bool> ft_received_;
  core::Vec6 wrench_ = core::Vec6::Zero();
  bool joint_received_ = false;
  StampParts joint_stamp_ = dds::kNoStamp;
  std::map<std::string, int> dropped_;
  std::string text_;
  ReplaySummary summary_;
  bool bag_problems_ = false;
};

}  // namespace

bool IsMcapInput(const std::string& input) {
  if (input == "-") {
    return false;
  }
  if (EndsWith(input, ".mcap")) {
    return true;
  }
  std::error_code ec;
  if (fs::is_directory(input, ec)) {
    return fs::exists(fs::path(input) / "metadata.yaml", ec);
  }
  std::ifstream in(input, std::ios::binary);
  char magic[8] = {};
  in.read(magic, 8);
  return in.gcount() == 8 && std::memcmp(magic, mcap::kMagic.data(), 8) == 0;
}

McapReplaySummary RunMcapReplay(const ReplayOptions& options, std::ostream& err) {
  McapReplay replay(options, err);
  McapReplaySummary summary;
  summary.replay = replay.Run();
  summary.bag_problems = replay.bag_problems();
  return summary;
}

int RunMcapReplayCommand(const ReplayOptions& options, std::ostream& err) {
  try {
    const McapReplaySummary result = RunMcapReplay(options, err);
    const ReplaySummary& summary = result.replay;
    err << "wbe replay: "
        << (summary.stop_signal != 0 ? "stopped by " + SignalName(summary.stop_signal) + " after "
                                     : "")
        << summary.lines << " joint states, " << summary.rejected << " rejected, "
        << summary.flagged << " flagged" << (result.bag_problems ? ", the bag has problems" : "")
        << "; " << summary.seconds << " s\n";
    const int code = summary.ExitCode();
    return code == 0 && result.bag_problems ? 1 : code;
  } catch (const mcap::McapError& e) {
    err << "wbe replay: error: " << e.what() << '\n';
    return 2;
  } catch (const std::exception& e) {
    err << "wbe replay: error: " << e.what() << '\n';
    return 2;
  }
}

}  // namespace wbe::service
