#include "service/replay_output.hpp"

#include <charconv>
#include <cmath>

#include "wbe/core/wire_names.hpp"

namespace wbe::service {

namespace {

std::string Key(std::string_view name) {
  std::string key;
  EstimateWriter::AppendString(name, &key);
  key += ':';
  return key;
}

/// Length of the valid UTF-8 sequence at s[i], or 0 when it is invalid.
std::size_t Utf8Length(std::string_view s, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = byte(i);
  std::size_t n = 0;
  unsigned min = 0;
  unsigned cp = 0;
  if (c >= 0xC2 && c <= 0xDF) {
    n = 2;
    cp = c & 0x1FU;
    min = 0x80;
  } else if (c >= 0xE0 && c <= 0xEF) {
    n = 3;
    cp = c & 0x0FU;
    min = 0x800;
  } else if (c >= 0xF0 && c <= 0xF4) {
    n = 4;
    cp = c & 0x07U;
    min = 0x10000;
  } else {
    return 0;
  }
  if (i + n > s.size()) {
    return 0;
  }
  for (std::size_t k = 1; k < n; ++k) {
    if ((byte(i + k) & 0xC0U) != 0x80U) {
      return 0;
    }
    cp = (cp << 6U) | (byte(i + k) & 0x3FU);
  }
  if (cp < min || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) {
    return 0;
  }
  return n;
}

/// The health names the output uses (a stable part of the replay output, docs/replay.md): the
/// one table of wire names (wbe/core/wire_names.hpp).
std::string_view HealthName(core::SensorHealth health) { return core::WireName(health); }
std::string_view SubModelHealthName(core::SubModelHealth health) { return core::WireName(health); }

}  // namespace

EstimateWriter::EstimateWriter(const core::Model& model) : model_(&model) {
  for (const core::Joint& joint : model.joints()) {
    joint_keys_.push_back(Key(joint.name));
  }
  for (const core::Frame& frame : model.frames()) {
    frame_keys_.push_back(Key(frame.name));
  }
  for (const core::FtSensor& sensor : model.sensors()) {
    sensor_keys_.push_back(Key(sensor.name));
  }
  for (const core::SubModel& submodel : model.submodels()) {
    submodel_keys_.push_back(Key(submodel.name));
  }
}

void EstimateWriter::AppendNumber(double value, std::string* text) {
  if (!std::isfinite(value)) {
    *text += "null";
    return;
  }
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  text->append(buffer, result.ptr);
}

void EstimateWriter::AppendString(std::string_view value, std::string* text) {
  static constexpr char kHex[] = "0123456789abcdef";
  *text += '"';
  for (std::size_t i = 0; i < value.size();) {
    const auto c = static_cast<unsigned char>(value[i]);
    if (c == '"' || c == '\\') {
      *text += '\\';
      *text += static_cast<char>(c);
      ++i;
    } else if (c == '\n') {
      *text += "\\n";
      ++i;
    } else if (c == '\t') {
      *text += "\\t";
      ++i;
    } else if (c < 0x20) {
      *text += "\\u00";
      *text += kHex[c >> 4U];
      *text += kHex[c & 0xFU];
      ++i;
    } else if (c < 0x80) {
      *text += static_cast<char>(c);
      ++i;
    } else if (const std::size_t n = Utf8Length(value, i); n > 0) {
      text->append(value.substr(i, n));
      i += n;
    } else {
      *text += "\\ufffd";
      ++i;
    }
  }
  *text += '"';
}

void EstimateWriter::AppendError(bool has_t, double t, std::string_view message,
                                 std::string* text) {
  *text += "{\"t\":";
  if (has_t) {
    AppendNumber(t, text);
  } else {
    *text += "null";
  }
  *text += ",\"error\":";
  AppendString(message, text);
  *text += '}';
}

void EstimateWriter::AppendKey(std::string_view key, std::string* text) {
  *text += ",\"";
  *text += key;
  *text += "\":";
}

bool EstimateWriter::AppendEstimate(double t, const core::EstimatorOutput& out,
                                    std::string* text, std::string_view optional_keys) const {
  bool flagged = false;
  for (const core::SensorHealth health : out.sensor_health) {
    flagged = flagged || health != core::SensorHealth::kOk;
  }
  for (const bool valid : out.submodel_valid) {
    flagged = flagged || !valid;
  }
  const auto joint_ok = [&](std::size_t j) {
    return !flagged || j >= out.joint_valid.size() || out.joint_valid[j];
  };
  const int nq = model_->nq();

  *text += "{\"t\":";
  AppendNumber(t, text);
  *text += ",\"joint_torques\":{";
  for (int j = 0; j < nq; ++j) {
    const auto jj = static_cast<std::size_t>(j);
    if (j > 0) {
      *text += ',';
    }
    *text += joint_keys_[jj];
    if (joint_ok(jj)) {
      AppendNumber(out.joint_torques[j], text);
    } else {
      *text += "null";
    }
  }
  *text += "},\"external_joint_torques\":{";
  for (int j = 0; j < nq; ++j) {
    const auto jj = static_cast<std::size_t>(j);
    if (j > 0) {
      *text += ',';
    }
    *text += joint_keys_[jj];
    if (joint_ok(jj)) {
      AppendNumber(out.external_joint_torques[j], text);
    } else {
      *text += "null";
    }
  }
  *text += "},\"contact_wrenches\":{";
  for (std::size_t c = 0; c < out.contacts.size() && c < out.contact_wrenches.size(); ++c) {
    if (c > 0) {
      *text += ',';
    }
    const core::FrameIndex frame = out.contacts[c].frame;
    *text += frame_keys_[static_cast<std::size_t>(frame)];
    const auto submodel = static_cast<std::size_t>(model_->SubModelOfFrame(frame));
    const bool valid =
        !flagged || submodel >= out.submodel_valid.size() || out.submodel_valid[submodel];
    if (!valid) {
      *text += "null";
      continue;
    }
    *text += '[';
    for (int i = 0; i < 6; ++i) {
      if (i > 0) {
        *text += ',';
      }
      AppendNumber(out.contact_wrenches[c][i], text);
    }
    *text += ']';
  }
  *text += '}';
  // The optional keys, in the order the caller wrote them (docs/replay.md, "Optional outputs").
  text->append(optional_keys);
  if (flagged) {
    *text += ",\"health\":{\"sensors\":{";
    bool first = true;
    for (std::size_t s = 0; s < out.sensor_health.size() && s < sensor_keys_.size(); ++s) {
      if (out.sensor_health[s] == core::SensorHealth::kOk) {
        continue;
      }
      if (!first) {
        *text += ',';
      }
      first = false;
      *text += sensor_keys_[s];
      AppendString(HealthName(out.sensor_health[s]), text);
    }
    *text += "},\"submodels\":{";
    first = true;
    for (std::size_t m = 0; m < out.submodel_valid.size() && m < submodel_keys_.size(); ++m) {
      if (out.submodel_valid[m]) {
        continue;
      }
      if (!first) {
        *text += ',';
      }
      first = false;
      *text += submodel_keys_[m];
      const core::SubModelHealth health = m < out.submodel_health.size()
                                              ? out.submodel_health[m]
                                              : core::SubModelHealth::kInvalidSensor;
      AppendString(SubModelHealthName(health), text);
    }
    *text += "}}";
  }
  AppendLocated(out, text);
  *text += '}';
  return flagged;
}

void EstimateWriter::AppendLocated(const core::EstimatorOutput& out, std::string* text) const {
  if (out.located.empty()) {
    return;  // localisation off: the key appears only when asked for
  }
  *text += ",\"located_contacts\":[";
  bool first = true;
  auto vec = [&](const core::Vec3& v) {
    *text += '[';
    for (int i = 0; i < 3; ++i) {
      if (i > 0) {
        *text += ',';
      }
      AppendNumber(v[i], text);
    }
    *text += ']';
  };
  for (const core::LocatedContact& lc : out.located) {
    if (lc.status == core::LocationStatus::kNoForce) {
      continue;  // below the force threshold (or withheld): no entry
    }
    if (!first) {
      *text += ',';
    }
    first = false;
    const bool found = lc.status == core::LocationStatus::kLocated ||
                       lc.status == core::LocationStatus::kAmbiguous;
    *text += "{\"sub_model\":";
    *text += std::to_string(lc.sub_model);
    *text += ",\"link\":";
    if (found) {
      AppendString(model_->frames()[static_cast<std::size_t>(lc.link)].name, text);
      *text += ",\"point\":";
      vec(lc.point);
      *text += ",\"force\":";
      vec(lc.force);
    } else {
      // Not located: no link and no point; the force is the residual's, base coordinates.
      *text += "null,\"point\":null,\"force\":null";
    }
    *text += ",\"status\":";
    AppendString(core::WireName(lc.status), text);
    *text += ",\"candidates\":[";
    for (int i = 0; i < lc.candidate_count; ++i) {
      if (i > 0) {
        *text += ',';
      }
      AppendString(model_->frames()[static_cast<std::size_t>(lc.candidates[i])].name, text);
    }
    *text += "]}";
  }
  *text += ']';
}

}  // namespace wbe::service
