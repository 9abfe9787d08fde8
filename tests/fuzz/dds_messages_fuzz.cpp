// The DDS message parsers of `wbe serve` (service/dds/messages.hpp): JointStateParser,
// JointAccelerationParser, WrenchParser, ParseImu, ParseImuAcceleration and ParseFloat64Array,
// fed with decoded messages built from the fuzz bytes (what Cyclone hands the service after
// deserializing: sequences whose buffers hold _length elements, NUL-terminated strings, any
// numbers and stamps). The first byte picks the parser. Invariants: a message accepted
// (kNone) writes finite values only; a dropped one leaves the output untouched.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "fuzz_util.hpp"
#include "service/dds/messages.hpp"

namespace {

using namespace wbe;
using namespace wbe::service::dds;

/// Storage for one decoded message's strings and sequences.
struct Arena {
  std::vector<std::string> strings;
  std::vector<char*> string_ptrs;
  std::vector<double> doubles;
  std::vector<std::vector<std::string>> per_joint_names;
  std::vector<std::vector<char*>> per_joint_ptrs;
  std::vector<std::vector<double>> per_joint_values;
  std::vector<msg::InterfaceValue> interfaces;
  std::string frame;
};

/// A name: mostly one the parsers know (a model joint, a sensor, its frame), else any bytes.
std::string Name(FuzzedDataProvider& in, const std::vector<std::string>& known) {
  if (!known.empty() && in.ConsumeIntegralInRange<int>(0, 7) != 0) {
    return known[in.ConsumeIntegralInRange<std::size_t>(0, known.size() - 1)];
  }
  std::string s = in.ConsumeRandomLengthString(24);
  return s.substr(0, s.find('\0'));
}

/// A length near `n` (the count a parser expects), or any small one.
std::uint32_t Length(FuzzedDataProvider& in, std::uint32_t n) {
  switch (in.ConsumeIntegralInRange<int>(0, 5)) {
    case 0:
      return in.ConsumeIntegralInRange<std::uint32_t>(0, n + 4);
    case 1:
      return n > 0 ? n - 1 : 0;
    case 2:
      return 0;
    default:
      return n;
  }
}

msg::Header Header(FuzzedDataProvider& in, Arena* a, const std::vector<std::string>& frames) {
  msg::Header h{};
  h.stamp.sec = in.ConsumeIntegral<std::int32_t>();
  h.stamp.nanosec = in.ConsumeBool() ? in.ConsumeIntegralInRange<std::uint32_t>(0, 999999999)
                                     : in.ConsumeIntegral<std::uint32_t>();
  a->frame = in.ConsumeBool() ? std::string() : Name(in, frames);
  h.frame_id = a->frame.data();
  return h;
}

StampParts Previous(FuzzedDataProvider& in) {
  if (in.ConsumeBool()) {
    return kNoStamp;
  }
  return {in.ConsumeIntegral<std::int32_t>(), in.ConsumeIntegral<std::uint32_t>()};
}

template <typename Seq, typename T>
Seq Sequence(std::vector<T>* storage) {
  Seq s{};
  s._maximum = s._length = static_cast<std::uint32_t>(storage->size());
  s._buffer = storage->empty() ? nullptr : storage->data();
  s._release = false;
  return s;
}

std::vector<double> Numbers(FuzzedDataProvider& in, std::uint32_t n) {
  std::vector<double> v(n);
  for (double& x : v) {
    x = fuzz::Number(in);
  }
  return v;
}

void Names(FuzzedDataProvider& in, std::uint32_t n, const std::vector<std::string>& known,
           Arena* a) {
  a->strings.clear();
  for (std::uint32_t i = 0; i < n; ++i) {
    a->strings.push_back(Name(in, known));
  }
  a->string_ptrs.clear();
  for (std::string& s : a->strings) {
    a->string_ptrs.push_back(s.data());
  }
}

const std::vector<std::string>& JointNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const auto& j : fuzz::Icub().joints()) {
      v.push_back(j.name);
    }
    return v;
  }();
  return names;
}

/// out is unchanged (`before`) or, on kNone, finite.
void Check(InputFault fault, const core::VecX& before, const core::VecX& out) {
  if (fault == InputFault::kNone) {
    fuzz::Require(out.allFinite(), "an accepted message writes finite values");
  } else {
    fuzz::Require(out.size() == before.size() && (out.array() == before.array()).all(),
                  "a dropped message leaves the output untouched");
  }
}

void JointState(FuzzedDataProvider& in) {
  const core::Model& model = fuzz::Icub();
  static JointStateParser with_velocity(model, true), without_velocity(model, false);
  JointStateParser& parser = in.ConsumeBool() ? with_velocity : without_velocity;
  Arena a;
  msg::JointState m{};
  m.header = Header(in, &a, {});
  const auto nq = static_cast<std::uint32_t>(model.nq());
  Names(in, Length(in, nq), JointNames(), &a);
  std::vector<double> q = Numbers(in, Length(in, nq)), dq = Numbers(in, Length(in, nq)),
                      effort = Numbers(in, Length(in, 2));
  m.name = Sequence<dds_sequence_string>(&a.string_ptrs);
  m.position = Sequence<dds_sequence_double>(&q);
  m.velocity = Sequence<dds_sequence_double>(&dq);
  m.effort = Sequence<dds_sequence_double>(&effort);
  const core::VecX q0 = core::VecX::Constant(model.nq(), 0.25);
  const core::VecX dq0 = core::VecX::Constant(model.nq(), -0.5);
  core::VecX q_out = q0, dq_out = dq0;
  bool has_velocity = false;
  const InputFault fault = parser.Parse(m, Previous(in), &q_out, &dq_out, &has_velocity);
  Check(fault, q0, q_out);
  Check(fault, dq0, dq_out);
}

void Accelerations(FuzzedDataProvider& in) {
  const core::Model& model = fuzz::Icub();
  static JointAccelerationParser parser(model);
  Arena a;
  msg::DynamicJointState m{};
  m.header = Header(in, &a, {});
  const auto nq = static_cast<std::uint32_t>(model.nq());
  Names(in, Length(in, nq), JointNames(), &a);
  m.joint_names = Sequence<dds_sequence_string>(&a.string_ptrs);
  const std::uint32_t ni = Length(in, nq);
  a.per_joint_names.resize(ni);
  a.per_joint_ptrs.resize(ni);
  a.per_joint_values.resize(ni);
  a.interfaces.resize(ni);
  static const std::vector<std::string> kInterfaces = {"acceleration", "position", "velocity",
                                                       "effort"};
  for (std::uint32_t j = 0; j < ni; ++j) {
    const std::uint32_t k = Length(in, 1 + in.ConsumeIntegralInRange<std::uint32_t>(0, 2));
    for (std::uint32_t i = 0; i < k; ++i) {
      a.per_joint_names[j].push_back(Name(in, kInterfaces));
    }
    for (std::string& s : a.per_joint_names[j]) {
      a.per_joint_ptrs[j].push_back(s.data());
    }
    a.per_joint_values[j] = Numbers(in, Length(in, k));
    a.interfaces[j].interface_names = Sequence<dds_sequence_string>(&a.per_joint_ptrs[j]);
    a.interfaces[j].values = Sequence<dds_sequence_double>(&a.per_joint_values[j]);
  }
  m.interface_values._maximum = m.interface_values._length = ni;
  m.interface_values._buffer = ni > 0 ? a.interfaces.data() : nullptr;
  m.interface_values._release = false;
  const core::VecX ddq0 = core::VecX::Constant(model.nq(), 0.125);
  core::VecX ddq = ddq0;
  Check(parser.Parse(m, Previous(in), &ddq), ddq0, ddq);
}

void Wrench(FuzzedDataProvider& in) {
  const core::Model& model = fuzz::Icub();
  static std::vector<WrenchParser> parsers = [&] {
    std::vector<WrenchParser> v;
    for (std::size_t s = 0; s < model.sensors().size(); ++s) {
      v.emplace_back(model, core::SensorIndex(static_cast<int>(s)));
    }
    return v;
  }();
  static const std::vector<std::string> frames = [&] {
    std::vector<std::string> v;
    for (const WrenchParser& p : parsers) {
      v.push_back(p.sensor_name());
    }
    for (const auto& f : model.frames()) {
      v.push_back(f.name);
    }
    return v;
  }();
  const WrenchParser& parser =
      parsers[in.ConsumeIntegralInRange<std::size_t>(0, parsers.size() - 1)];
  Arena a;
  msg::WrenchStamped m{};
  m.header = Header(in, &a, frames);
  m.wrench.force = {fuzz::Number(in), fuzz::Number(in), fuzz::Number(in)};
  m.wrench.torque = {fuzz::Number(in), fuzz::Number(in), fuzz::Number(in)};
  const core::Vec6 w0 = core::Vec6::Constant(3.0);
  core::Vec6 w = w0;
  Check(parser.Parse(m, Previous(in), &w), w0, w);
}

msg::Vector3 Vector(FuzzedDataProvider& in) {
  return {fuzz::Number(in), fuzz::Number(in), fuzz::Number(in)};
}

void Imu(FuzzedDataProvider& in) {
  static const std::vector<std::string> frames = {"root_link", "imu_frame", "head"};
  const std::string expected = Name(in, frames);
  Arena a;
  const core::Vec3 a0 = core::Vec3::Constant(1.0), w0 = core::Vec3::Constant(2.0);
  core::Vec3 acc = a0, omega = w0;
  if (in.ConsumeBool()) {
    msg::Imu m{};
    m.header = Header(in, &a, frames);
    m.orientation = {fuzz::Number(in), fuzz::Number(in), fuzz::Number(in), fuzz::Number(in)};
    m.angular_velocity = Vector(in);
    m.linear_acceleration = Vector(in);
    m.orientation_covariance[0] = fuzz::Number(in);
    const InputFault fault = ParseImu(m, Previous(in), expected, &acc, &omega);
    Check(fault, a0, acc);
    Check(fault, w0, omega);
  } else {
    msg::AccelStamped m{};
    m.header = Header(in, &a, frames);
    m.accel.linear = Vector(in);
    m.accel.angular = Vector(in);
    Check(ParseImuAcceleration(m, Previous(in), expected, &acc), a0, acc);
  }
}

void Float64Array(FuzzedDataProvider& in) {
  const std::uint32_t n = in.ConsumeIntegralInRange<std::uint32_t>(0, 8);
  std::vector<double> values = Numbers(in, Length(in, n));
  msg::Float64MultiArray m{};
  m.data = Sequence<dds_sequence_double>(&values);
  std::vector<double> out(n, 7.0);
  const bool ok = ParseFloat64Array(m, out);
  for (const double v : out) {
    fuzz::Require(ok ? std::isfinite(v) : v == 7.0, "Float64MultiArray: finite or untouched");
  }
}

}  // namespace

// The model is loaded before fuzzing starts (LLVMFuzzerInitialize), so that its seconds under
// ASan at -O0 do not count against the first input's -timeout.
extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
  (void)wbe::fuzz::Icub();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider in(data, size);
  switch (in.ConsumeIntegralInRange<int>(0, 4)) {
    case 0:
      JointState(in);
      break;
    case 1:
      Accelerations(in);
      break;
    case 2:
      Wrench(in);
      break;
    case 3:
      Imu(in);
      break;
    default:
      Float64Array(in);
      break;
  }
  return 0;
}
