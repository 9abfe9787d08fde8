#include "synthetic.hpp"

#include <charconv>
#include <stdexcept>

namespace wbe::replay_test {

namespace {

void AppendVector(const double* values, int n, std::string* out) {
  *out += '[';
  for (int i = 0; i < n; ++i) {
    if (i > 0) {
      *out += ',';
    }
    *out += FormatDouble(values[i]);
  }
  *out += ']';
}

}  // namespace

std::string FormatDouble(double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return {buffer, result.ptr};
}

SyntheticGenerator::SyntheticGenerator(const core::Model& model,
                                       const std::vector<std::string>& contacts,
                                       std::uint64_t seed)
    : model_(&model), data_(model), rng_(seed), J_(6, model.nq()) {
  const core::SubModelIndex base_submodel = model.SubModelOfFrame(0);
  for (const std::string& name : contacts) {
    const core::FrameIndex frame = model.FrameIndexOf(name);
    if (model.SubModelOfFrame(frame) == base_submodel) {
      if (balancing_contact_ >= 0) {
        throw std::invalid_argument("two contacts in the base sub-model");
      }
      balancing_contact_ = static_cast<int>(contacts_.size());
    }
    contacts_.push_back(frame);
  }
  if (balancing_contact_ < 0) {
    throw std::invalid_argument("no contact in the base sub-model");
  }
}

SyntheticSample SyntheticGenerator::Next(double t, double wrench_scale, bool pure_forces) {
  const core::Model& model = *model_;
  const int nq = model.nq();
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  SyntheticSample s;
  s.t = t;
  s.q.resize(nq);
  s.dq.resize(nq);
  s.ddq.resize(nq);
  for (int j = 0; j < nq; ++j) {
    const core::Joint& joint = model.joints()[static_cast<std::size_t>(j)];
    if (joint.has_position_limits && joint.upper > joint.lower) {
      std::uniform_real_distribution<double> in_limits(joint.lower, joint.upper);
      s.q[j] = in_limits(rng_);
    } else {
      s.q[j] = unit(rng_);
    }
    s.dq[j] = unit(rng_);
    s.ddq[j] = 2.0 * unit(rng_);
  }
  // Any orientation of the base in the world; a moving base.
  const Eigen::Quaterniond orientation =
      Eigen::Quaterniond(unit(rng_), unit(rng_), unit(rng_), unit(rng_)).normalized();
  const core::Mat3 R_world_base = orientation.toRotationMatrix();
  const core::Vec3 gravity(0.0, 0.0, -9.81);
  const core::Vec3 a_world(unit(rng_), unit(rng_), unit(rng_));
  s.base.proper_acceleration = R_world_base.transpose() * (a_world - gravity);
  s.base.angular_velocity = core::Vec3(unit(rng_), unit(rng_), unit(rng_)) * 0.5;
  s.base.angular_acceleration = core::Vec3(unit(rng_), unit(rng_), unit(rng_));

  // Random wrenches at the limbs' contacts, none yet at the balancing one.
  std::vector<core::ExternalWrench> external(contacts_.size());
  for (std::size_t c = 0; c < contacts_.size(); ++c) {
    external[c].frame = contacts_[c];
    if (static_cast<int>(c) != balancing_contact_) {
      for (int i = 0; i < 3; ++i) {
        external[c].F_frame[i] = 30.0 * wrench_scale * unit(rng_);
        external[c].F_frame[i + 3] = pure_forces ? 0.0 : 3.0 * wrench_scale * unit(rng_);
      }
    }
  }
  core::VecX tau(nq);
  if (core::Rnea(model, &data_, s.q, s.dq, s.ddq, s.base, external, tau) != core::Status::kOk) {
    throw std::runtime_error("Rnea failed");
  }
  // The balancing contact supplies what the whole body still needs (data.base_wrench, at the
  // base origin in base axes), moved to its own frame.
  const core::Transform X_base_c =
      core::FramePose(model, data_, contacts_[static_cast<std::size_t>(balancing_contact_)]);
  external[static_cast<std::size_t>(balancing_contact_)].F_frame =
      X_base_c.ForceToChild(data_.base_wrench);
  if (core::Rnea(model, &data_, s.q, s.dq, s.ddq, s.base, external, tau) != core::Status::kOk) {
    throw std::runtime_error("Rnea failed");
  }
  if (data_.base_wrench.norm() > 1e-8) {
    throw std::runtime_error("the balancing contact did not balance the body");
  }
  s.joint_torques = tau;
  s.ft.resize(model.sensors().size());
  for (std::size_t i = 0; i < model.sensors().size(); ++i) {
    if (core::SensorWrench(model, data_, static_cast<core::SensorIndex>(i), &s.ft[i]) !=
        core::Status::kOk) {
      throw std::runtime_error("SensorWrench failed");
    }
  }
  s.external_joint_torques = core::VecX::Zero(nq);
  for (const core::ExternalWrench& w : external) {
    if (core::FrameJacobian(model, data_, w.frame, core::JacobianFrame::kLocal, J_) !=
        core::Status::kOk) {
      throw std::runtime_error("FrameJacobian failed");
    }
    s.external_joint_torques += J_.transpose() * w.F_frame;
    s.contact_wrenches.push_back(w.F_frame);
  }
  return s;
}

std::string SyntheticGenerator::InputLine(const SyntheticSample& s) const {
  const core::Model& model = *model_;
  std::string out = "{\"t\":" + FormatDouble(s.t);
  const char* names[] = {"q", "dq", "ddq"};
  const core::VecX* values[] = {&s.q, &s.dq, &s.ddq};
  for (int k = 0; k < 3; ++k) {
    out += ",\"" + std::string(names[k]) + "\":{";
    for (int j = 0; j < model.nq(); ++j) {
      out += (j > 0 ? ",\"" : "\"") + model.joints()[static_cast<std::size_t>(j)].name +
             "\":" + FormatDouble((*values[k])[j]);
    }
    out += '}';
  }
  out += ",\"base\":{\"proper_acceleration\":";
  AppendVector(s.base.proper_acceleration.data(), 3, &out);
  out += ",\"angular_velocity\":";
  AppendVector(s.base.angular_velocity.data(), 3, &out);
  out += ",\"angular_acceleration\":";
  AppendVector(s.base.angular_acceleration.data(), 3, &out);
  out += "},\"ft\":{";
  for (std::size_t i = 0; i < s.ft.size(); ++i) {
    out += (i > 0 ? ",\"" : "\"") + model.sensors()[i].name + "\":";
    AppendVector(s.ft[i].data(), 6, &out);
  }
  out += "}}";
  return out;
}

std::string SyntheticGenerator::TruthLine(const SyntheticSample& s) const {
  const core::Model& model = *model_;
  std::string out = "{\"t\":" + FormatDouble(s.t);
  const char* names[] = {"joint_torques", "external_joint_torques"};
  const core::VecX* values[] = {&s.joint_torques, &s.external_joint_torques};
  for (int k = 0; k < 2; ++k) {
    out += ",\"" + std::string(names[k]) + "\":{";
    for (int j = 0; j < model.nq(); ++j) {
      out += (j > 0 ? ",\"" : "\"") + model.joints()[static_cast<std::size_t>(j)].name +
             "\":" + FormatDouble((*values[k])[j]);
    }
    out += '}';
  }
  out += ",\"contact_wrenches\":{";
  for (std::size_t c = 0; c < contacts_.size(); ++c) {
    out += (c > 0 ? ",\"" : "\"") + model.frames()[static_cast<std::size_t>(contacts_[c])].name +
           "\":";
    AppendVector(s.contact_wrenches[c].data(), 6, &out);
  }
  out += "}}";
  return out;
}

}  // namespace wbe::replay_test
