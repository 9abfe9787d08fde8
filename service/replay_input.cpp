#include "service/replay_input.hpp"

#include "service/replay_json_fast.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>

namespace wbe::service {

namespace {

constexpr int kMaxDepth = 16;

/// Quotes a user-supplied name for a message, shortening absurdly long ones.
std::string Quote(std::string_view name) {
  constexpr std::size_t kMax = 80;
  if (name.size() > kMax) {
    return "'" + std::string(name.substr(0, kMax)) + "...'";
  }
  return "'" + std::string(name) + "'";
}

std::string NamesList(const std::vector<std::string>& names, std::size_t max_items) {
  std::string out;
  for (std::size_t i = 0; i < names.size() && i < max_items; ++i) {
    out += (i > 0 ? ", " : "") + names[i];
  }
  if (names.size() > max_items) {
    out += ", ... (" + std::to_string(names.size() - max_items) + " more)";
  }
  return out;
}

constexpr const char* kBaseFields[] = {"proper_acceleration", "angular_velocity",
                                       "angular_acceleration"};
constexpr const char* kJointMaps[] = {"q", "dq", "ddq"};

enum TopKey : std::uint8_t {
  kKeyT,
  kKeyQ,
  kKeyDq,
  kKeyDdq,
  kKeyBase,
  kKeyFt,
  kKeyContacts,
  kKeyTruth,
  kKeySensors
};
/// The spec's keys, then the two extension keys `wbe sim` logs carry (docs/sim.md): their
/// values must be objects and are skipped unread.
constexpr const char* kTopKeys[] = {"t",  "q",        "dq",    "ddq",    "base",
                                    "ft", "contacts", "truth", "sensors"};
constexpr int kNumTopKeys = 9;

}  // namespace

struct ReplayLineParser::Handler {
  enum class Container : std::uint8_t {
    kTop,
    kJoints,
    kBase,
    kFt,
    kContacts,
    kContactObject,
    kVector,
    kSkip
  };
  /// What the value after the last key must be.
  enum class Pending : std::uint8_t {
    kNone,
    kT,
    kJointValue,
    kJointsObject,
    kBaseObject,
    kFtObject,
    kContactsArray,
    kVector,
    kContactFrame,
    kContactKind,
    kExtensionObject,  ///< `truth` or `sensors`: an object, skipped
  };
  /// Whose vector is being read (for messages).
  enum class VectorOwner : std::uint8_t { kBase, kSensor, kUnusedSensor, kContactDirection };

  explicit Handler(const ReplayLineParser& parser)
      : p(parser),
        joint_seen{std::vector<char>(static_cast<std::size_t>(parser.model_->nq())),
                   std::vector<char>(static_cast<std::size_t>(parser.model_->nq())),
                   std::vector<char>(static_cast<std::size_t>(parser.model_->nq()))},
        joint_order{std::vector<int>(static_cast<std::size_t>(parser.model_->nq()), 0),
                    std::vector<int>(static_cast<std::size_t>(parser.model_->nq()), 0),
                    std::vector<int>(static_cast<std::size_t>(parser.model_->nq()), 0)},
        sensor_seen(parser.model_->sensors().size()),
        unused_seen(parser.model_->all_sensor_names().size()) {}

  void Reset(ReplaySample* sample) {
    s = sample;
    for (auto& seen : joint_seen) {
      std::fill(seen.begin(), seen.end(), 0);
    }
    std::fill(sensor_seen.begin(), sensor_seen.end(), 0);
    std::fill(unused_seen.begin(), unused_seen.end(), 0);
    top_seen = 0;
    base_seen = 0;
    depth = 0;
    pending = Pending::kNone;
    failed = false;
    skip_t_next = false;
    s->error.clear();
    s->has_t = false;
    s->has_contacts = false;
    s->contacts.clear();
    s->unused_sensors_given.clear();
    std::fill(s->ft_present.begin(), s->ft_present.end(), 0);
    s->input.t = 0.0;
    s->input.q.setZero();
    s->input.dq.setZero();
    s->input.ddq.setZero();
    s->input.imu.proper_acceleration.setZero();
    s->input.imu.angular_velocity.setZero();
    s->input.imu.angular_acceleration.setZero();
    s->input.contacts_override = {};
  }

  // ---- errors -------------------------------------------------------------------------------
  /// Records the first error and switches to skip mode (the rest of the line is only scanned
  /// for `t`, so that the error record can carry it).
  bool Fail(std::string message) {
    if (!failed) {
      s->error = std::move(message);
      failed = true;
    }
    return true;
  }

  std::string VectorPath() const {
    switch (vec_owner) {
      case VectorOwner::kBase:
        return std::string("base.") + kBaseFields[vec_index];
      case VectorOwner::kSensor:
        return "ft." + p.model_->sensors()[static_cast<std::size_t>(vec_index)].name;
      case VectorOwner::kUnusedSensor:
        return "ft." + p.model_->all_sensor_names()[static_cast<std::size_t>(vec_index)];
      case VectorOwner::kContactDirection:
        return "contacts[" + std::to_string(contact_index) + "].direction";
    }
    return "?";
  }

  std::string PendingPath() const {
    switch (pending) {
      case Pending::kT:
        return "t";
      case Pending::kJointValue:
        return std::string(kJointMaps[which]) + "." +
               p.model_->joints()[static_cast<std::size_t>(joint)].name;
      case Pending::kJointsObject:
        return kJointMaps[which];
      case Pending::kBaseObject:
        return "base";
      case Pending::kFtObject:
        return "ft";
      case Pending::kContactsArray:
        return "contacts";
      case Pending::kVector:
        return VectorPath();
      case Pending::kContactFrame:
        return "contacts[" + std::to_string(contact_index) + "].frame";
      case Pending::kContactKind:
        return "contacts[" + std::to_string(contact_index) + "].kind";
      case Pending::kExtensionObject:
        return kTopKeys[extension_key];
      case Pending::kNone:
        break;
    }
    return "?";
  }

  std::string Expected() const {
    switch (pending) {
      case Pending::kT:
      case Pending::kJointValue:
        return "a number";
      case Pending::kJointsObject:
        return "an object of joint names to numbers";
      case Pending::kBaseObject:
        return "an object {proper_acceleration, angular_velocity, angular_acceleration}";
      case Pending::kFtObject:
        return "an object of sensor names to 6-number lists";
      case Pending::kContactsArray:
        return "a list of contact frames";
      case Pending::kVector:
        return "a list of " + std::to_string(vec_expected) + " numbers";
      case Pending::kContactFrame:
      case Pending::kContactKind:
        return "a string";
      case Pending::kExtensionObject:
        return "an object (a wbe sim extension, skipped)";
      case Pending::kNone:
        break;
    }
    return "a value";
  }

  bool TypeError(const char* got) {
    return Fail(PendingPath() + ": expected " + Expected() + ", got " + got);
  }

  // ---- containers -----------------------------------------------------------------------------
  bool Push(Container c) {
    if (depth >= kMaxDepth) {
      Fail("nesting deeper than " + std::to_string(kMaxDepth) + " levels");
      return false;  // stop: nothing sensible remains
    }
    stack[depth++] = c;
    return true;
  }

  [[nodiscard]] Container Top() const { return stack[depth - 1]; }

  [[nodiscard]] bool InObject() const {
    const Container c = Top();
    return c == Container::kTop || c == Container::kJoints || c == Container::kBase ||
           c == Container::kFt || c == Container::kContactObject;
  }

  void BeginVector(double* target, int expected) {
    vec_target = target;
    vec_expected = expected;
    vec_count = 0;
  }

  // ---- scalars --------------------------------------------------------------------------------
  bool Number(double value) {
    if (depth == 0) {
      return Fail("expected a JSON object, got a number");
    }
    if (!failed && Top() == Container::kSkip) {
      return true;  // inside a skipped extension object
    }
    if (failed) {
      if (depth == 1 && skip_t_next && std::isfinite(value)) {
        s->input.t = value;
        s->has_t = true;
      }
      skip_t_next = false;
      return true;
    }
    const Container c = Top();
    if (c == Container::kVector) {
      if (!std::isfinite(value)) {
        return Fail(VectorPath() + "[" + std::to_string(vec_count) + "]: non-finite number");
      }
      if (vec_count < vec_expected) {
        vec_target[vec_count] = value;
      }
      ++vec_count;
      return true;
    }
    if (c == Container::kContacts) {
      return Fail("contacts[" + std::to_string(contact_index) +
                  "]: expected a frame name or an object {frame, kind, direction}, got a number");
    }
    if (!InObject()) {
      return true;
    }
    const Pending what = pending;
    if (what != Pending::kT && what != Pending::kJointValue) {
      return TypeError("a number");
    }
    if (!std::isfinite(value)) {
      return Fail(PendingPath() + ": non-finite number");
    }
    pending = Pending::kNone;
    if (what == Pending::kT) {
      s->input.t = value;
      s->has_t = true;
    } else {
      core::VecX& target = which == 0 ? s->input.q : (which == 1 ? s->input.dq : s->input.ddq);
      target[joint] = value;
    }
    return true;
  }

  bool OtherScalar(const char* kind) {
    if (depth == 0) {
      return Fail(std::string("expected a JSON object, got ") + kind);
    }
    if (!failed && Top() == Container::kSkip) {
      return true;
    }
    if (failed) {
      skip_t_next = false;
      return true;
    }
    const Container c = Top();
    if (c == Container::kVector) {
      return Fail(VectorPath() + "[" + std::to_string(vec_count) + "]: expected a number, got " +
                  kind);
    }
    if (c == Container::kContacts) {
      return Fail("contacts[" + std::to_string(contact_index) +
                  "]: expected a frame name or an object {frame, kind, direction}, got " + kind);
    }
    return TypeError(kind);
  }

  bool Null() { return OtherScalar("null"); }
  bool Boolean(bool /*value*/) { return OtherScalar("a boolean"); }

  bool String(const std::string& value) {
    if (depth == 0) {
      return Fail("expected a JSON object, got a string");
    }
    if (!failed && Top() == Container::kSkip) {
      return true;
    }
    if (failed) {
      skip_t_next = false;
      return true;
    }
    const Container c = Top();
    if (c == Container::kContacts) {
      contact = core::Contact{};
      if (!ContactFrame(value)) {
        return true;
      }
      return AddContact();
    }
    if (c == Container::kVector) {
      return Fail(VectorPath() + "[" + std::to_string(vec_count) +
                  "]: expected a number, got a string");
    }
    if (pending == Pending::kContactFrame) {
      pending = Pending::kNone;
      contact_has_frame = ContactFrame(value);
      return true;
    }
    if (pending == Pending::kContactKind) {
      pending = Pending::kNone;
      if (value == "wrench") {
        contact.kind = core::ContactKind::kWrench;
      } else if (value == "force") {
        contact.kind = core::ContactKind::kForce;
      } else if (value == "force_direction") {
        contact.kind = core::ContactKind::kForceDirection;
      } else {
        return Fail("contacts[" + std::to_string(contact_index) +
                    "].kind: expected one of wrench, force, force_direction; got " +
                    Quote(value));
      }
      return true;
    }
    return TypeError("a string");
  }

  // ---- contacts -------------------------------------------------------------------------------
  bool ContactFrame(const std::string& name) {
    const auto it = p.frame_index_.find(name);
    if (it == p.frame_index_.end()) {
      Fail("contacts[" + std::to_string(contact_index) + "]: unknown frame " + Quote(name));
      return false;
    }
    contact.frame = it->second;
    return true;
  }

  bool AddContact() {
    for (const core::Contact& other : s->contacts) {
      if (other.frame == contact.frame) {
        return Fail("contacts[" + std::to_string(contact_index) + "]: frame '" +
                    p.model_->frames()[static_cast<std::size_t>(contact.frame)].name +
                    "' is listed twice");
      }
    }
    s->contacts.push_back(contact);
    ++contact_index;
    return true;
  }

  // ---- objects and arrays ---------------------------------------------------------------------
  bool StartObject() {
    if (depth == 0) {
      return Push(Container::kTop);
    }
    if (failed || Top() == Container::kSkip) {
      return Push(Container::kSkip);
    }
    const Container c = Top();
    if (c == Container::kContacts) {
      contact = core::Contact{};
      contact_has_frame = false;
      contact_has_direction = false;
      contact_key_seen = 0;
      return Push(Container::kContactObject);
    }
    if (c == Container::kVector) {
      Fail(VectorPath() + "[" + std::to_string(vec_count) + "]: expected a number, got an object");
      return Push(Container::kSkip);
    }
    const Pending what = pending;
    pending = Pending::kNone;
    switch (what) {
      case Pending::kJointsObject:
        joint_position = 0;
        return Push(Container::kJoints);
      case Pending::kBaseObject:
        return Push(Container::kBase);
      case Pending::kFtObject:
        return Push(Container::kFt);
      case Pending::kExtensionObject:
        return Push(Container::kSkip);
      default:
        pending = what;
        TypeError("an object");
        return Push(Container::kSkip);
    }
  }

  bool StartArray() {
    if (depth == 0) {
      Fail("expected a JSON object, got a list");
      return Push(Container::kSkip);
    }
    if (failed || Top() == Container::kSkip) {
      return Push(Container::kSkip);
    }
    const Container c = Top();
    if (c == Container::kContacts) {
      Fail("contacts[" + std::to_string(contact_index) +
           "]: expected a frame name or an object {frame, kind, direction}, got a list");
      return Push(Container::kSkip);
    }
    if (c == Container::kVector) {
      Fail(VectorPath() + "[" + std::to_string(vec_count) + "]: expected a number, got a list");
      return Push(Container::kSkip);
    }
    const Pending what = pending;
    if (what == Pending::kContactsArray) {
      pending = Pending::kNone;
      contact_index = 0;
      s->has_contacts = true;
      return Push(Container::kContacts);
    }
    if (what == Pending::kVector) {
      pending = Pending::kNone;
      return Push(Container::kVector);
    }
    TypeError("a list");
    return Push(Container::kSkip);
  }

  bool EndObject() {
    const Container c = stack[--depth];
    if (failed) {
      return true;
    }
    if (c == Container::kContactObject) {
      if (!contact_has_frame) {
        return Fail("contacts[" + std::to_string(contact_index) + "]: missing 'frame'");
      }
      if (contact.kind == core::ContactKind::kForceDirection) {
        if (!contact_has_direction) {
          return Fail("contacts[" + std::to_string(contact_index) +
                      "]: kind force_direction needs 'direction': [x, y, z]");
        }
        const double norm = contact.direction.norm();
        if (!(norm > 1e-9)) {
          return Fail("contacts[" + std::to_string(contact_index) +
                      "].direction: must not be zero");
        }
        contact.direction /= norm;
      } else if (contact_has_direction) {
        return Fail("contacts[" + std::to_string(contact_index) +
                    "].direction: applies only to kind force_direction");
      }
      return AddContact();
    }
    if (pending != Pending::kNone) {
      return true;  // cannot happen: the lexer requires a value after a key
    }
    return true;
  }

  bool EndArray() {
    const Container c = stack[--depth];
    if (failed) {
      return true;
    }
    if (c == Container::kVector) {
      if (vec_count != vec_expected) {
        return Fail(VectorPath() + ": expected " + std::to_string(vec_expected) +
                    " numbers, got " + std::to_string(vec_count));
      }
      if (vec_owner == VectorOwner::kContactDirection) {
        contact.direction = Eigen::Map<const core::Vec3>(scratch);
        contact_has_direction = true;
      }
    } else if (c == Container::kContacts && s->contacts.empty()) {
      return Fail("contacts: an empty list (omit the key to keep the configured contacts)");
    }
    return true;
  }

  bool Key(const std::string& name) {
    if (failed) {
      skip_t_next = depth == 1 && name == "t";
      return true;
    }
    switch (Top()) {
      case Container::kTop:
        return TopKey(name);
      case Container::kJoints: {
        // Logs list the joints in the same order on every line: try the joint that came at
        // this position last time before hashing.
        auto& order = joint_order[static_cast<std::size_t>(which)];
        const std::size_t position = joint_position++;
        int index = -1;
        if (position < order.size() &&
            p.model_->joints()[static_cast<std::size_t>(order[position])].name == name) {
          index = order[position];
        } else {
          const auto it = p.joint_index_.find(name);
          if (it == p.joint_index_.end()) {
            return Fail(std::string(kJointMaps[which]) + ": unknown joint " + Quote(name) +
                        " (not a moving joint of the model)");
          }
          index = it->second;
          if (position < order.size()) {
            order[position] = index;
          }
        }
        auto& seen = joint_seen[static_cast<std::size_t>(which)];
        if (seen[static_cast<std::size_t>(index)] != 0) {
          return Fail(std::string(kJointMaps[which]) + ": joint " + Quote(name) +
                      " given twice");
        }
        seen[static_cast<std::size_t>(index)] = 1;
        joint = index;
        pending = Pending::kJointValue;
        return true;
      }
      case Container::kBase: {
        for (int i = 0; i < 3; ++i) {
          if (name == kBaseFields[i]) {
            if ((base_seen & (1U << i)) != 0) {
              return Fail(std::string("base.") + kBaseFields[i] + ": given twice");
            }
            base_seen |= 1U << i;
            core::Vec3& target = i == 0   ? s->input.imu.proper_acceleration
                                 : i == 1 ? s->input.imu.angular_velocity
                                          : s->input.imu.angular_acceleration;
            vec_owner = VectorOwner::kBase;
            vec_index = i;
            BeginVector(target.data(), 3);
            pending = Pending::kVector;
            return true;
          }
        }
        return Fail("base: unknown key " + Quote(name) +
                    " (allowed: proper_acceleration, angular_velocity, angular_acceleration)");
      }
      case Container::kFt: {
        if (const auto it = p.sensor_index_.find(name); it != p.sensor_index_.end()) {
          const auto index = static_cast<std::size_t>(it->second);
          if (sensor_seen[index] != 0) {
            return Fail("ft: sensor " + Quote(name) + " given twice");
          }
          sensor_seen[index] = 1;
          s->ft_present[index] = 1;
          vec_owner = VectorOwner::kSensor;
          vec_index = it->second;
          BeginVector(s->input.ft[index].data(), 6);
          pending = Pending::kVector;
          return true;
        }
        if (const auto it = p.unused_sensor_index_.find(name);
            it != p.unused_sensor_index_.end()) {
          const auto index = static_cast<std::size_t>(it->second);
          if (unused_seen[index] != 0) {
            return Fail("ft: sensor " + Quote(name) + " given twice");
          }
          unused_seen[index] = 1;
          s->unused_sensors_given.push_back(it->second);
          vec_owner = VectorOwner::kUnusedSensor;
          vec_index = it->second;
          BeginVector(scratch, 6);
          pending = Pending::kVector;
          return true;
        }
        std::vector<std::string> used;
        for (const core::FtSensor& sensor : p.model_->sensors()) {
          used.push_back(sensor.name);
        }
        return Fail("ft: unknown F/T sensor " + Quote(name) + " (sensors in use: " +
                    (used.empty() ? std::string("none") : NamesList(used, 12)) + ")");
      }
      case Container::kContactObject: {
        static constexpr const char* kKeys[] = {"frame", "kind", "direction"};
        int k = -1;
        for (int i = 0; i < 3; ++i) {
          if (name == kKeys[i]) {
            k = i;
          }
        }
        if (k < 0) {
          return Fail("contacts[" + std::to_string(contact_index) + "]: unknown key " +
                      Quote(name) + " (allowed: frame, kind, direction)");
        }
        if ((contact_key_seen & (1U << k)) != 0) {
          return Fail("contacts[" + std::to_string(contact_index) + "]." + kKeys[k] +
                      ": given twice");
        }
        contact_key_seen |= 1U << k;
        if (k == 0) {
          pending = Pending::kContactFrame;
        } else if (k == 1) {
          pending = Pending::kContactKind;
        } else {
          vec_owner = VectorOwner::kContactDirection;
          BeginVector(scratch, 3);
          pending = Pending::kVector;
        }
        return true;
      }
      default:
        return true;
    }
  }

  bool TopKey(const std::string& name) {
    int k = -1;
    for (int i = 0; i < kNumTopKeys; ++i) {
      if (name == kTopKeys[i]) {
        k = i;
      }
    }
    if (k < 0) {
      return Fail("unknown key " + Quote(name) +
                  " (allowed: t, q, dq, ddq, base, ft, contacts; and truth, sensors from wbe sim)");
    }
    if ((top_seen & (1U << k)) != 0) {
      return Fail(std::string(kTopKeys[k]) + ": given twice");
    }
    top_seen |= 1U << k;
    switch (k) {
      case kKeyT:
        pending = Pending::kT;
        break;
      case kKeyQ:
      case kKeyDq:
      case kKeyDdq:
        which = k - kKeyQ;
        pending = Pending::kJointsObject;
        break;
      case kKeyBase:
        pending = Pending::kBaseObject;
        break;
      case kKeyFt:
        pending = Pending::kFtObject;
        break;
      case kKeyContacts:
        pending = Pending::kContactsArray;
        break;
      case kKeyTruth:
      case kKeySensors:
        extension_key = k;
        pending = Pending::kExtensionObject;
        break;
      default:
        break;
    }
    return true;
  }

  void SyntaxError(std::size_t column, std::string message) {
    if (failed) {
      return;  // keep the first reason
    }
    failed = true;
    s->error = message.starts_with("non-finite") ? message + " (at column " +
                                                       std::to_string(column) + ")"
                                                 : "malformed JSON at column " +
                                                       std::to_string(column) + ": " + message;
  }

  const ReplayLineParser& p;
  ReplaySample* s = nullptr;
  std::vector<char> joint_seen[3];
  /// Per q/dq/ddq: the joint index met at each position on the last line (a prediction).
  std::vector<int> joint_order[3];
  std::size_t joint_position = 0;
  std::vector<char> sensor_seen;
  std::vector<char> unused_seen;
  unsigned top_seen = 0;
  unsigned base_seen = 0;
  Container stack[kMaxDepth] = {};
  int depth = 0;
  Pending pending = Pending::kNone;
  bool failed = false;
  bool skip_t_next = false;
  int which = 0;  ///< 0 q, 1 dq, 2 ddq
  int extension_key = kKeyTruth;
  int joint = 0;
  VectorOwner vec_owner = VectorOwner::kBase;
  int vec_index = 0;
  double* vec_target = nullptr;
  int vec_expected = 0;
  int vec_count = 0;
  double scratch[6] = {};
  core::Contact contact;
  int contact_index = 0;
  bool contact_has_frame = false;
  bool contact_has_direction = false;
  unsigned contact_key_seen = 0;
};

ReplaySample MakeReplaySample(const core::Estimator& estimator) {
  ReplaySample sample;
  sample.input = estimator.MakeInput();
  const core::Model& model = estimator.model();
  sample.ft_present.assign(model.sensors().size(), 0);
  sample.input.ft.resize(model.sensors().size(), core::Vec6::Zero());
  sample.input.ft_time.resize(model.sensors().size(), 0.0);
  sample.input.ft_temperature.resize(model.sensors().size(), 25.0);
  sample.contacts.reserve(model.frames().size());
  sample.error.reserve(256);
  return sample;
}

ReplayLineParser::ReplayLineParser(const core::Estimator& estimator)
    : model_(&estimator.model()), estimator_(&estimator) {
  const core::Model& model = estimator.model();
  for (int j = 0; j < model.nq(); ++j) {
    joint_index_.emplace(model.joints()[static_cast<std::size_t>(j)].name, j);
  }
  for (std::size_t s = 0; s < model.sensors().size(); ++s) {
    sensor_index_.emplace(model.sensors()[s].name, static_cast<int>(s));
  }
  const auto& all = model.all_sensor_names();
  for (std::size_t s = 0; s < all.size(); ++s) {
    if (sensor_index_.count(all[s]) == 0) {
      unused_sensor_index_.emplace(all[s], static_cast<int>(s));
    }
  }
  for (std::size_t f = 0; f < model.frames().size(); ++f) {
    frame_index_.emplace(model.frames()[f].name, static_cast<int>(f));
  }
  handler_ = std::make_unique<Handler>(*this);
  reader_ = std::make_unique<FastJsonLineReader<Handler>>();
  const char* json = std::getenv("WBE_REPLAY_JSON");
  reference_reader_ = json != nullptr && std::string_view(json) == "reference";
}

ReplayLineParser::~ReplayLineParser() = default;

bool ReplayLineParser::Parse(std::string_view line, ReplaySample* sample) {
  Handler& h = *handler_;
  h.Reset(sample);
  if (reference_reader_) {
    JsonLineReader<Handler>(line, &h, &key_buffer_).Read();
  } else {
    reader_->Read(line, &h, &key_buffer_);
  }
  if (h.failed) {
    if (sample->error.empty()) {
      sample->error = "malformed JSON";
    }
    return false;
  }
  if (h.depth != 0) {
    sample->error = "malformed JSON: unterminated object";
    return false;
  }
  if ((h.top_seen & (1U << kKeyT)) == 0) {
    sample->error = "missing 't'";
    return false;
  }
  if ((h.top_seen & (1U << kKeyQ)) == 0) {
    sample->error = "missing 'q' (it must name every moving joint)";
    return false;
  }
  std::vector<std::string> missing;
  const auto& q_seen = h.joint_seen[0];
  for (std::size_t j = 0; j < q_seen.size(); ++j) {
    if (q_seen[j] == 0) {
      missing.push_back(model_->joints()[j].name);
    }
  }
  if (!missing.empty()) {
    sample->error = "q: missing joint" + std::string(missing.size() > 1 ? "s " : " ") +
                    NamesList(missing, 8) + " (q must name every moving joint)";
    return false;
  }
  if ((h.top_seen & (1U << kKeyBase)) == 0) {
    sample->error = "missing 'base' (at least base.proper_acceleration)";
    return false;
  }
  if ((h.base_seen & 1U) == 0) {
    sample->error = "base: missing 'proper_acceleration'";
    return false;
  }
  if (sample->has_contacts) {
    // The estimator's own rules (one full set per sub-model, well-posed), not a copy of them.
    std::string reason = estimator_->CheckContacts(sample->contacts);
    if (constexpr std::string_view kPrefix = "estimator contacts: ";
        reason.compare(0, kPrefix.size(), kPrefix) == 0) {
      reason.erase(0, kPrefix.size());  // the line's error already says "contacts: "
    }
    if (!reason.empty()) {
      sample->error = "contacts: " + reason;
      return false;
    }
    sample->input.contacts_override = sample->contacts;
  }
  return true;
}

}  // namespace wbe::service
