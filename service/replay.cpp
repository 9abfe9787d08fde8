#include "service/replay.hpp"
#include "service/replay_offsets.hpp"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iostream>
#include <memory>
#include <mutex>
#include <sstream>
#include <thread>

#include "service/config.hpp"
#include "service/localisation_setup.hpp"
#include "service/replay_input.hpp"
#include "service/replay_output.hpp"
#include "service/replay_setup.hpp"
#include "service/replay_mcap.hpp"
#include "wbe/core/cycle.hpp"
#include "service/signals.hpp"
#include "wbe/core/estimator.hpp"
#include "wbe/core/model.hpp"
#include "wbe/resolver/resolver.hpp"

namespace wbe::service {

namespace {

std::string Join(const std::vector<std::string>& items, std::string_view separator = ", ") {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    out += (i > 0 ? std::string(separator) : std::string()) + items[i];
  }
  return out;
}

std::string FormatSeconds(double value) {
  std::ostringstream s;
  s.precision(6);
  s << value;
  return s.str();
}

/// Sub-models and their links, for the "no contacts" message.
std::string DescribeSubModels(const core::Model& model) {
  std::vector<std::string> parts;
  for (const core::SubModel& sub : model.submodels()) {
    std::vector<std::string> links;
    for (const core::BodyIndex b : sub.bodies) {
      for (const std::string& link : model.bodies()[static_cast<std::size_t>(b)].links) {
        links.push_back(link);
      }
    }
    if (links.size() > 6) {
      const std::size_t more = links.size() - 6;
      links.resize(6);
      links.push_back("... (" + std::to_string(more) + " more)");
    }
    parts.push_back("'" + sub.name + "' (" + Join(links) + ")");
  }
  return Join(parts, "; ");
}

/// Flags override the config: the result carries "command line" locations for messages.
void ApplyFlags(const ReplayOptions& options, Config* config) {
  const auto flag_location = [](const std::string& flag, std::size_t index) {
    ConfigLocation where;
    where.file = "command line";
    where.key = flag + (index == std::string::npos ? "" : "[" + std::to_string(index) + "]");
    return where;
  };
  if (!options.model.empty()) {
    config->robot.model = options.model;
    config->robot.model_where = flag_location("--model", std::string::npos);
  }
  if (options.base_frame) {
    config->robot.base_frame = *options.base_frame;
    config->robot.base_frame_where = flag_location("--base-frame", std::string::npos);
  }
  if (options.sensors) {
    config->robot.sensors = *options.sensors;
    config->robot.sensors_where.clear();
    for (std::size_t i = 0; i < options.sensors->size(); ++i) {
      config->robot.sensors_where.push_back(flag_location("--sensors", i));
    }
  }
  if (options.contacts) {
    std::vector<ContactConfig> contacts;
    for (std::size_t i = 0; i < options.contacts->size(); ++i) {
      ContactConfig contact;
      contact.frame = (*options.contacts)[i];
      contact.where = flag_location("--contacts", i);
      for (const ContactConfig& other : contacts) {
        if (other.frame == contact.frame) {
          throw ReplayError("--contacts: frame '" + contact.frame + "' is listed twice");
        }
      }
      contacts.push_back(std::move(contact));
    }
    config->estimator.contacts = std::move(contacts);
    config->estimator.contacts_where = flag_location("--contacts", std::string::npos);
  }
}

}  // namespace

ReplaySetup SetupReplay(const ReplayOptions& options) {
  ReplaySetup setup;
  if (!options.config.empty()) {
    setup.config = LoadConfig(options.config);
  } else if (options.model.empty()) {
    setup.config = LoadDefaultConfig();
    setup.notes.push_back("no --config and no --model: using the default configuration " +
                          setup.config.source);
  } else {
    setup.config.source = "command line";  // no limbs: replay's output has no per-limb field
  }
  Config& config = setup.config;
  ApplyFlags(options, &config);

  // A flag's path is relative to the working directory; the config's to its file (LoadConfig).
  std::filesystem::path urdf;
  if (!options.model.empty()) {
    try {
      urdf = resolver::ResolveRobotModel(options.model);
    } catch (const std::exception& e) {
      throw ReplayError(std::string("--model: ") + e.what());
    }
  } else {
    if (config.robot.model.empty()) {
      throw ReplayError(config.source + ": no robot model: give --model or robot.model");
    }
    urdf = ResolveModelPath(config);
  }

  // Names first, against the model with every sensor and the URDF root, so that a bad name
  // gets a message that points at the flag or the config line; then the model for the run.
  {
    const core::Model names = core::Model::FromUrdfFile(urdf);
    ValidateAgainstModel(config, names);
  }
  setup.model =
      std::make_unique<core::Model>(core::Model::FromUrdfFile(urdf, MakeModelOptions(config)));
  const core::Model& model = *setup.model;

  if (!config.estimator.contacts || config.estimator.contacts->empty()) {
    throw ReplayError("no contact frames: give --contacts (one frame per sub-model) or "
                      "estimator.contacts in --config. The sub-models of " + urdf.string() +
                      " with sensors [" +
                      Join([&] {
                        std::vector<std::string> names;
                        for (const core::FtSensor& s : model.sensors()) {
                          names.push_back(s.name);
                        }
                        return names;
                      }()) +
                      "] are: " + DescribeSubModels(model));
  }
  if (options.locate) {
    EnableLocalisation(model, &config);
  }
  setup.estimator_options = MakeEstimatorOptions(config, model);
  if (setup.estimator_options.localisation.surfaces) {
    // The locator remembers its last point (the rule for ambiguous samples).
    setup.sequential = true;
    setup.sequential_reason = "contact localisation (it remembers the last located point)";
    setup.notes.push_back(DescribeLocalisation(model, setup.estimator_options.localisation));
  }
  // The limbs the config names (the output format has no per-limb field, so this only keeps
  // the estimator's setup the service's).
  for (const LimbConfig& limb : config.limbs) {
    setup.estimator_options.limbs.push_back({limb.name, limb.joints});
  }
  // The replay format's `base` record is the motion of the base frame itself.
  if (!config.estimator.imu_frame.empty() && config.estimator.imu_frame != model.base_link()) {
    setup.notes.push_back(config.estimator.imu_frame_where.Describe() + ": imu_frame '" +
                          config.estimator.imu_frame +
                          "' is not used by replay: the input's base record is the motion of "
                          "the base frame '" + model.base_link() + "'");
  }
  setup.estimator_options.imu_frame = core::kNone;

  if (config.estimator.derivatives == core::DerivativeSource::kEstimate) {
    setup.sequential = true;
    setup.sequential_reason = "estimator.derivatives is 'estimate' (a causal filter over q)";
    setup.notes.push_back("dq and ddq of the input are ignored: estimator.derivatives is "
                          "'estimate'");
  }
  for (const FtConfig& ft : config.ft) {
    if (ft.preprocessing.lowpass_cutoff_hz > 0.0 && model.FindSensor(ft.sensor)) {
      setup.sequential = true;
      setup.sequential_reason = ft.where.Describe() + ": a low-pass filter on " + ft.sensor;
    }
  }
  if (options.track_offsets) {
    setup.sequential = true;
    setup.sequential_reason = "--track-offsets (each sample's offsets come from the previous)";
  }
  if (setup.sequential) {
    setup.notes.push_back("samples depend on each other (" + setup.sequential_reason +
                          "): estimating in order on one thread");
  }
  return setup;
}

namespace {

/// One input line's buffers; reused from chunk to chunk.
struct Slot {
  std::string_view line;  ///< into LineReader's block, valid for the chunk
  std::size_t line_number = 0;
  ReplaySample sample;
  core::EstimatorOutput output;
  bool parsed = false;
  core::AssembledSample assembled;  ///< what the cycle's input stage found
  bool rejected = false;
  bool flagged = false;
  std::string text;     ///< the output record
  std::string message;  ///< for stderr, when rejected or flagged
};

/// Reads chunks of lines on its own thread, one chunk ahead of the estimation, without copying
/// each line: a chunk's lines are views into its block, valid until the next call to Next.
/// Two blocks alternate; each grows to hold the longest chunk seen, so memory stays bounded.
class AsyncReader {
 public:
  AsyncReader(std::istream& in, std::string name, std::size_t max_lines)
      : in_(in), name_(std::move(name)), max_lines_(max_lines), thread_([this] { Loop(); }) {}
  ~AsyncReader() {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    changed_.notify_all();
    thread_.join();
  }
  AsyncReader(const AsyncReader&) = delete;
  AsyncReader& operator=(const AsyncReader&) = delete;

  /// The next chunk: up to max_lines lines without '\n' or a trailing '\r'; empty at the end.
  /// Releases the previous chunk. Throws ReplayError on a read error.
  const std::vector<std::string_view>& Next() {
    std::unique_lock<std::mutex> lock(mutex_);
    if (held_ >= 0) {
      buffers_[held_].filled = false;
      held_ = -1;
      changed_.notify_all();
    }
    changed_.wait(lock, [this] { return buffers_[next_].filled; });
    held_ = next_;
    next_ ^= 1;
    if (!error_.empty()) {
      throw ReplayError(error_);
    }
    return buffers_[held_].lines;
  }

  /// Bytes read so far (for the progress line).
  [[nodiscard]] std::uintmax_t bytes() const { return bytes_.load(); }

 private:
  struct Buffer {
    std::vector<char> block = std::vector<char>(1 << 20);
    std::size_t data_end = 0;   ///< bytes in the block
    std::size_t lines_end = 0;  ///< end of the last complete line; the rest is carried over
    std::vector<std::pair<std::size_t, std::size_t>> spans;
    std::vector<std::string_view> lines;
    bool filled = false;
  };

  void Loop() {
    int index = 0;
    const Buffer* previous = nullptr;
    while (true) {
      Buffer& b = buffers_[index];
      {
        std::unique_lock<std::mutex> lock(mutex_);
        changed_.wait(lock, [&] { return !b.filled || stop_; });
        if (stop_) {
          return;
        }
      }
      Fill(previous, &b);
      const bool last = b.lines.empty();
      {
        const std::lock_guard<std::mutex> lock(mutex_);
        b.filled = true;
      }
      changed_.notify_all();
      if (last) {
        return;
      }
      previous = &b;
      index ^= 1;
    }
  }

  /// Fills `b` with the partial line left in `previous`, then reads until max_lines lines.
  /// `previous` may be in use by the main thread, which only reads its complete lines.
  void Fill(const Buffer* previous, Buffer* b) {
    b->spans.clear();
    b->lines.clear();
    const std::size_t carry = previous == nullptr ? 0 : previous->data_end - previous->lines_end;
    if (b->block.size() < 2 * carry) {
      b->block.resize(2 * carry);
    }
    if (carry > 0) {
      std::memcpy(b->block.data(), previous->block.data() + previous->lines_end, carry);
    }
    b->data_end = carry;
    std::size_t line_start = 0;
    std::size_t scan = 0;
    while (b->spans.size() < max_lines_) {
      const void* newline = std::memchr(b->block.data() + scan, '\n', b->data_end - scan);
      if (newline != nullptr) {
        const auto at =
            static_cast<std::size_t>(static_cast<const char*>(newline) - b->block.data());
        b->spans.emplace_back(line_start, at);
        line_start = at + 1;
        scan = line_start;
        continue;
      }
      scan = b->data_end;
      if (eof_) {
        if (line_start < b->data_end) {  // a last line without '\n'
          b->spans.emplace_back(line_start, b->data_end);
          line_start = b->data_end;
        }
        break;
      }
      if (b->data_end == b->block.size()) {
        b->block.resize(b->block.size() * 2);
      }
      in_.read(b->block.data() + b->data_end,
               static_cast<std::streamsize>(b->block.size() - b->data_end));
      const auto got = static_cast<std::size_t>(in_.gcount());
      b->data_end += got;
      bytes_ += got;
      if (in_.bad()) {
        const std::lock_guard<std::mutex> lock(mutex_);
        error_ = name_ + ": read error after " + std::to_string(bytes_.load()) + " bytes";
      }
      if (got == 0 || !in_) {
        eof_ = true;
      }
    }
    b->lines_end = line_start;
    for (const auto& [from, to] : b->spans) {
      std::size_t end = to;
      if (end > from && b->block[end - 1] == '\r') {
        --end;
      }
      b->lines.emplace_back(b->block.data() + from, end - from);
    }
  }

  std::istream& in_;
  const std::string name_;
  const std::size_t max_lines_;
  Buffer buffers_[2];
  std::mutex mutex_;
  std::condition_variable changed_;
  int held_ = -1;  ///< the buffer the main thread is using
  int next_ = 0;   ///< the buffer it gets next
  bool stop_ = false;
  bool eof_ = false;  ///< reader thread only
  std::string error_;
  std::atomic<std::uintmax_t> bytes_{0};
  std::thread thread_;  ///< last: starts after the members it uses
};

/// Writes finished chunks on its own thread, so that the next chunk is estimated while the
/// previous one is written (writing took a fifth of a one-thread run). One chunk in flight.
class AsyncWriter {
 public:
  explicit AsyncWriter(std::ostream& out) : out_(out), thread_([this] { Loop(); }) {}
  ~AsyncWriter() {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    thread_.join();
  }
  AsyncWriter(const AsyncWriter&) = delete;
  AsyncWriter& operator=(const AsyncWriter&) = delete;

  /// Hands over `texts` (one record each; swapped, so the caller gets recycled strings back)
  /// once the previous chunk is written. Throws ReplayError when a write failed.
  void Submit(std::vector<std::string>* texts, std::size_t count, std::size_t last_line) {
    std::unique_lock<std::mutex> lock(mutex_);
    idle_.wait(lock, [this] { return !busy_; });
    ThrowIfFailed();
    texts_.swap(*texts);
    if (texts->size() < texts_.size()) {
      texts->resize(texts_.size());
    }
    count_ = count;
    last_line_ = last_line;
    busy_ = true;
    lock.unlock();
    wake_.notify_all();
  }

  /// Waits for the last chunk and flushes. Throws ReplayError when a write failed.
  void Finish() {
    std::unique_lock<std::mutex> lock(mutex_);
    idle_.wait(lock, [this] { return !busy_; });
    ThrowIfFailed();
    out_.flush();
    if (!out_) {
      throw ReplayError("cannot write the output (at the end)");
    }
  }

 private:
  void ThrowIfFailed() const {
    if (failed_after_ > 0) {
      throw ReplayError("cannot write the output (after input line " +
                        std::to_string(failed_after_) + ")");
    }
  }

  void Loop() {
    std::string buffer;
    std::unique_lock<std::mutex> lock(mutex_);
    while (true) {
      wake_.wait(lock, [this] { return busy_ || stop_; });
      if (!busy_) {
        return;
      }
      lock.unlock();
      buffer.clear();
      for (std::size_t i = 0; i < count_; ++i) {
        buffer += texts_[i];
        buffer += '\n';
      }
      out_.write(buffer.data(), static_cast<std::streamsize>(buffer.size()));
      const bool ok = static_cast<bool>(out_);
      lock.lock();
      if (!ok && failed_after_ == 0) {
        failed_after_ = last_line_;
      }
      busy_ = false;
      idle_.notify_all();
    }
  }

  std::ostream& out_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::condition_variable idle_;
  std::vector<std::string> texts_;
  std::size_t count_ = 0;
  std::size_t last_line_ = 0;
  std::size_t failed_after_ = 0;
  bool busy_ = false;
  bool stop_ = false;
  std::thread thread_;  ///< last: starts after the members it uses
};

class Progress {
 public:
  Progress(bool enabled, std::ostream& err, std::uintmax_t total_bytes)
      : enabled_(enabled), err_(err), total_bytes_(total_bytes) {}

  void Update(std::size_t lines, std::uintmax_t bytes, bool force = false) {
    if (!enabled_) {
      return;
    }
    const auto now = std::chrono::steady_clock::now();
    if (!force && now - last_ < std::chrono::milliseconds(250)) {
      return;
    }
    last_ = now;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    std::ostringstream line;
    line << "\r\033[Kwbe replay: " << lines << " lines";
    if (total_bytes_ > 0) {
      line << " (" << static_cast<int>(100.0 * static_cast<double>(bytes) /
                                       static_cast<double>(total_bytes_))
           << "%)";
    }
    if (elapsed > 0.0) {
      line << ", " << static_cast<long long>(static_cast<double>(lines) / elapsed)
           << " lines/s";
    }
    err_ << line.str() << std::flush;
    shown_ = true;
  }

  /// Clears the progress line before a message.
  void Clear() {
    if (shown_) {
      err_ << "\r\033[K";
      shown_ = false;
    }
  }

 private:
  bool enabled_;
  std::ostream& err_;
  std::uintmax_t total_bytes_;
  bool shown_ = false;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point last_{};
};

std::string HealthMessage(const core::Model& model, const ReplaySample& sample,
                          const core::EstimatorOutput& out, double stale_after) {
  std::vector<std::string> parts;
  for (std::size_t s = 0; s < out.sensor_health.size(); ++s) {
    const core::SensorHealth health = out.sensor_health[s];
    if (health == core::SensorHealth::kOk) {
      continue;
    }
    std::string part = "sensor '" + model.sensors()[s].name + "' ";
    if (health == core::SensorHealth::kStale) {
      const double last = sample.input.ft_time[s];
      if (last <= core::kNeverReceived) {
        part += "stale (no reading yet)";
      } else {
        part += "stale (last reading at t=" + FormatSeconds(last) + ", " +
                FormatSeconds(sample.input.t - last) + " s old > stale_after " +
                FormatSeconds(stale_after) + " s)";
      }
    } else if (health == core::SensorHealth::kSaturated) {
      part += "saturated (a raw component reached its ft.<sensor>.saturation limit)";
    } else {
      part += std::string(core::ToString(health));
    }
    parts.push_back(part);
  }
  for (std::size_t m = 0; m < out.submodel_health.size(); ++m) {
    if (out.submodel_health[m] == core::SubModelHealth::kSingular) {
      parts.push_back("sub-model '" + model.submodels()[m].name +
                      "': its contact set is singular at this configuration");
    }
  }
  return "flagged: " + Join(parts, "; ") +
         "; the estimates that depend on it are withheld (null)";
}

}  // namespace

ReplaySummary RunReplay(const ReplayOptions& options, std::istream& in,
                        const std::string& input_name, std::ostream& out, std::ostream& err) {
  ReplaySetup setup = SetupReplay(options);
  const core::Model& model = *setup.model;
  for (const std::string& note : setup.notes) {
    err << "wbe replay: note: " << note << '\n';
  }

  const int max_threads = options.threads > 0 ? options.threads : omp_get_max_threads();
  const int estimate_threads = setup.sequential ? 1 : std::max(1, max_threads);
  const int parse_threads = std::max(1, max_threads);

  // One estimator and one parser per thread: Estimator is not thread-safe.
  std::vector<std::unique_ptr<core::Estimator>> estimators;
  for (int i = 0; i < estimate_threads; ++i) {
    try {
      estimators.push_back(std::make_unique<core::Estimator>(model, setup.estimator_options));
    } catch (const core::EstimatorError& e) {
      throw ReplayError(setup.config.estimator.contacts_where.Describe() + ": " + e.what());
    }
  }
  std::vector<std::unique_ptr<ReplayLineParser>> parsers;
  for (int i = 0; i < parse_threads; ++i) {
    parsers.push_back(std::make_unique<ReplayLineParser>(*estimators.front()));
  }
  const EstimateWriter writer(model);
  // --track-offsets: the online tracker after each estimate (core::EstimateStep, as in
  // core::EstimationCycle::Run).
  std::optional<core::OffsetTracker> tracker;
  if (options.track_offsets) {
    try {
      tracker.emplace(MakeReplayTracker(setup.config, estimators.front().get()));
    } catch (const core::EstimatorError& e) {
      throw ReplayError(setup.config.estimator.offset_tracking.where.Describe() + ": " +
                        e.what());
    }
  }

  const std::size_t chunk = std::max<std::size_t>(1, options.chunk_lines);
  std::vector<Slot> slots(chunk);
  for (Slot& slot : slots) {
    slot.sample = MakeReplaySample(*estimators.front());
    slot.output = estimators.front()->MakeOutput();
  }

  // The estimation cycle's input stage, in input order: held readings, staleness times.
  core::CycleInputs held(model, setup.estimator_options);
  const std::size_t nsensors = model.sensors().size();
  std::vector<char> unused_noted(model.all_sensor_names().size(), 0);

  std::uintmax_t total_bytes = 0;
  if (options.progress && options.input != "-") {
    std::error_code ec;
    total_bytes = std::filesystem::file_size(options.input, ec);
    if (ec) {
      total_bytes = 0;
    }
  }
  Progress progress(options.progress, err, total_bytes);

  // Estimates one parsed slot whose ft readings, times and temperatures are filled in.
  const auto estimate = [&](Slot& slot, core::Estimator& estimator) {
    // A line's contacts override holds for that line only (EstimatorInput::contacts_override).
    // The cycle's step (core::EstimateStep): the estimate, the IMU rule and, with
    // --track-offsets (then in order on one thread), the tracker: offsets for the next line.
    const core::Status status =
        core::EstimateStep(slot.sample.input, slot.assembled, &estimator,
                           tracker ? &*tracker : nullptr, &slot.output)
            .status;
    if (status != core::Status::kOk) {
      std::string reason = "estimator: " + std::string(core::ToString(status));
      if (status == core::Status::kIllPosed && slot.sample.has_contacts) {
        reason = "contacts: " + estimator.CheckContacts(slot.sample.contacts);
      } else if (status == core::Status::kBadSize && slot.sample.has_contacts) {
        reason = "contacts: more contacts than the estimator reserved room for";
      }
      slot.rejected = true;
      slot.sample.error = reason;
      EstimateWriter::AppendError(true, slot.sample.input.t, reason, &slot.text);
      slot.message = "error: " + reason;
      return;
    }
    slot.flagged = writer.AppendEstimate(slot.sample.input.t, slot.output, &slot.text);
    if (tracker) {
      AppendOffsetKeys(model, *tracker, &slot.text);
    }
    if (slot.flagged) {
      slot.message =
          HealthMessage(model, slot.sample, slot.output, setup.estimator_options.stale_after);
    }
  };

  ReplaySummary summary;
  summary.threads = estimate_threads;
  summary.sequential = setup.sequential;
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::string> texts(chunk);
  AsyncWriter writer_thread(out);
  AsyncReader reader(in, input_name, chunk);
  std::size_t line_number = 0;

  while (true) {
    if (StopRequested()) {  // SIGINT/SIGTERM under wbe replay's StopSignals: between chunks
      summary.stop_signal = StopSignal();
      break;
    }
    const std::vector<std::string_view>& lines = reader.Next();
    if (lines.empty()) {
      break;
    }
    const std::size_t n = lines.size();
    const auto count = static_cast<long>(n);
    for (std::size_t i = 0; i < n; ++i) {
      slots[i].line = lines[i];
      slots[i].line_number = ++line_number;
    }

    // 1. Parse every line: lines are independent, so any thread takes any line.
#pragma omp parallel for num_threads(parse_threads) schedule(dynamic, 16)
    for (long i = 0; i < count; ++i) {
      Slot& slot = slots[static_cast<std::size_t>(i)];
      const auto tid = static_cast<std::size_t>(omp_get_thread_num());
      slot.text.clear();
      slot.rejected = false;
      slot.flagged = false;
      slot.parsed = parsers[tid]->Parse(slot.line, &slot.sample);
      if (!slot.parsed) {
        slot.rejected = true;
        EstimateWriter::AppendError(slot.sample.has_t, slot.sample.input.t, slot.sample.error,
                                    &slot.text);
        slot.message = "error: " + slot.sample.error;
      }
    }

    // 2. In order, the cycle's input stage: a sensor missing from a line keeps its last reading
    //    and that reading's time, so that the estimator sees it go stale. A line carries its
    //    base motion (angular acceleration included) and ddq (the format's zeros when absent).
    for (std::size_t i = 0; i < n; ++i) {
      Slot& slot = slots[i];
      if (!slot.parsed) {
        continue;
      }
      core::EstimatorInput& input = slot.sample.input;
      held.PushImu(input.t, input.imu.proper_acceleration, input.imu.angular_velocity,
                   &input.imu.angular_acceleration);
      for (std::size_t s = 0; s < nsensors; ++s) {
        if (slot.sample.ft_present[s] != 0) {
          held.PushFt(static_cast<core::SensorIndex>(s), input.t, input.ft[s]);
        }
      }
      slot.assembled = held.Assemble(input.t, true, &input);
      for (const int unused : slot.sample.unused_sensors_given) {
        auto& noted = unused_noted[static_cast<std::size_t>(unused)];
        if (noted == 0) {
          noted = 1;
          progress.Clear();
          err << "wbe replay: note: " << input_name << ":" << slot.line_number
              << ": readings of F/T sensor '"
              << model.all_sensor_names()[static_cast<std::size_t>(unused)]
              << "' are ignored: it is not among the sensors in use (--sensors)\n";
        }
      }
    }

    // 3. Estimate: in parallel (one estimator per thread), or every line in order on one
    //    thread when samples depend on each other (filters).
#pragma omp parallel for num_threads(estimate_threads) schedule(dynamic, 16)
    for (long i = 0; i < count; ++i) {
      Slot& slot = slots[static_cast<std::size_t>(i)];
      if (slot.parsed) {
        estimate(slot, *estimators[static_cast<std::size_t>(omp_get_thread_num())]);
      }
    }

    // 4. Report in input order, and write (on the writer thread, while the next chunk runs).
    for (std::size_t i = 0; i < n; ++i) {
      Slot& slot = slots[i];
      if (slot.rejected || slot.flagged) {
        progress.Clear();
        err << input_name << ":" << slot.line_number << ": " << slot.message << '\n';
        summary.rejected += slot.rejected ? 1 : 0;
        summary.flagged += slot.flagged ? 1 : 0;
      }
      texts[i].swap(slot.text);
    }
    writer_thread.Submit(&texts, n, line_number);
    summary.lines += n;
    progress.Update(summary.lines, reader.bytes());
  }
  writer_thread.Finish();
  progress.Update(summary.lines, reader.bytes(), true);
  progress.Clear();
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

int RunReplayCommand(const ReplayOptions& options, std::ostream& err) {
  if (IsMcapInput(options.input)) {  // a ROS 2 bag: service/replay_mcap.hpp
    return RunMcapReplayCommand(options, err);
  }
  try {
    std::ifstream input_file;
    std::istream* in = &std::cin;
    std::string input_name = "<stdin>";
    if (options.input != "-") {
      input_file.open(options.input, std::ios::binary);
      if (!input_file) {
        throw ReplayError("--input: cannot open '" + options.input + "'");
      }
      in = &input_file;
      input_name = options.input;
    }
    std::ofstream output_file;
    std::ostream* out = &std::cout;
    if (options.output != "-") {
      output_file.open(options.output, std::ios::binary | std::ios::trunc);
      if (!output_file) {
        throw ReplayError("--output: cannot create '" + options.output + "'");
      }
      out = &output_file;
    }
    const ReplaySummary summary = RunReplay(options, *in, input_name, *out, err);
    err << "wbe replay: "
        << (summary.stop_signal != 0 ? "stopped by " + SignalName(summary.stop_signal) + " after "
                                     : "")
        << summary.lines << " lines, " << summary.rejected << " rejected, "
        << summary.flagged << " flagged; " << summary.threads << " thread"
        << (summary.threads == 1 ? "" : "s") << (summary.sequential ? " (sequential)" : "")
        << ", " << FormatSeconds(summary.seconds) << " s\n";
    return summary.ExitCode();
  } catch (const std::exception& e) {
    err << "wbe replay: error: " << e.what() << '\n';
    return 2;
  }
}

}  // namespace wbe::service
