#include "service/dds/serve_outputs.hpp"

#include <algorithm>

#include "service/dds/serve.hpp"
#include "service/serve_config.hpp"

namespace wbe::service::dds {

ServeOutputs::ServeOutputs(const Participant& participant, const Topics& topics,
                           const Config& config, const core::Model& model)
    : participant_(participant),
      topics_(topics),
      model_(model),
      qos_(OutputQos(config.dds)),
      estimate_every_(OutputEvery(config.dds, "estimate", config.estimator.sample_period)),
      torques_every_(OutputEvery(config.dds, "joint_torques", config.estimator.sample_period)),
      limbs_every_(OutputEvery(config.dds, "external_torques", config.estimator.sample_period)),
      contacts_every_(OutputEvery(config.dds, "contacts", config.estimator.sample_period)),
      estimate_builder_(std::make_unique<EstimateBuilder>(model)),
      done_writer_(participant, topics.setpoints_done, qos_) {
  if (estimate_every_ > 0) {
    estimate_writer_ = Writer<msg::Estimate>(participant, topics.estimate, qos_);
  }
  if (torques_every_ > 0) {
    torque_writer_ = Writer<msg::JointState>(participant, topics.joint_torques, qos_);
  }
  std::vector<std::string> all_names;
  for (const core::Joint& j : model.joints()) {
    all_names.push_back(j.name);
  }
  torque_builder_ = std::make_unique<JointStateBuilder>(all_names, false, false, true);
  for (const LimbConfig& limb : config.limbs) {
    limb_joints_.push_back(LimbJointIndices(limb, model));
    limb_builders_.push_back(std::make_unique<JointStateBuilder>(limb.joints, false, false, true));
    setpoint_builders_.push_back(
        std::make_unique<Float64ArrayBuilder>(limb.name, static_cast<int>(limb.joints.size())));
    limb_writers_.push_back(limbs_every_ > 0 ? Writer<msg::JointState>(
                                                   participant, topics.ExternalTorques(limb.name),
                                                   qos_)
                                             : Writer<msg::JointState>());
    setpoint_writers_.emplace_back(participant, topics.Setpoints(limb.name), qos_);
  }
  // Located contacts: one pair of topics per localised sub-model, in the locator's order
  // (ascending sub-model index, as EstimatorOutput::located).
  const Config::Estimator::Localisation& loc = config.estimator.localisation;
  if (loc.enabled && contacts_every_ > 0) {
    std::vector<core::SubModelIndex> order;
    for (const std::string& name : loc.sub_models) {
      for (std::size_t s = 0; s < model.submodels().size(); ++s) {
        if (model.submodels()[s].name == name) {
          order.push_back(static_cast<core::SubModelIndex>(s));
        }
      }
    }
    std::sort(order.begin(), order.end());
    for (core::SubModelIndex s : order) {
      located_.push_back(std::make_unique<LocatedOut>(
          participant, topics.prefix + "located/" + model.submodels()[s].name, qos_));
      located_.back()->wrench.header.frame_id = empty_;
      located_.back()->point.header.frame_id = empty_;
    }
  }
}

void ServeOutputs::SetContacts(std::span<const core::Contact> contacts) {
  contacts_.clear();
  contact_names_.clear();
  for (const core::Contact& contact : contacts) {
    const std::string& frame = model_.frames()[contact.frame].name;
    if (contacts_every_ > 0) {
      contacts_.push_back(
          std::make_unique<ContactOut>(participant_, topics_.Contact(frame), qos_, frame));
    }
    contact_names_.push_back(frame);
  }
  estimate_builder_->SetContacts(contact_names_);
}

void ServeOutputs::PublishConsolidated(StampParts stamp, bool valid, bool imu_fresh,
                                       const core::EstimatorOutput& out, ServeLog* log) {
  ++sample_;
  if (!Due(estimate_every_)) {
    return;
  }
  estimate_builder_->Set(stamp, valid, imu_fresh, sample_, out);
  if (estimate_writer_.Write(estimate_builder_->message()) < 0) {
    log->Line(LogKey::kPublish, "cannot publish on %s", estimate_writer_.topic_name().c_str());
  }
}

void ServeOutputs::PublishEstimate(StampParts stamp, const core::EstimatorOutput& out,
                                   ServeLog* log) {
  for (std::size_t l = 0; Due(limbs_every_) && l < limb_builders_.size(); ++l) {
    JointStateBuilder& b = *limb_builders_[l];
    std::span<double> effort = b.effort();
    for (std::size_t i = 0; i < effort.size(); ++i) {
      effort[i] = out.external_joint_torques[limb_joints_[l][i]];
    }
    b.SetStamp(stamp);
    if (limb_writers_[l].Write(b.message()) < 0) {
      log->Line(LogKey::kPublish, "cannot publish on %s", limb_writers_[l].topic_name().c_str());
    }
  }
  if (Due(torques_every_)) {
    std::span<double> torque = torque_builder_->effort();
    for (std::size_t j = 0; j < torque.size(); ++j) {
      torque[j] = out.joint_torques[static_cast<Eigen::Index>(j)];
    }
    torque_builder_->SetStamp(stamp);
    (void)torque_writer_.Write(torque_builder_->message());
  }
  const std::size_t ncontacts =
      Due(contacts_every_) ? std::min(contacts_.size(), out.contact_wrenches.size()) : 0;
  for (std::size_t k = 0; k < ncontacts; ++k) {
    contacts_[k]->builder.Set(stamp, out.contact_wrenches[k]);
    (void)contacts_[k]->writer.Write(contacts_[k]->builder.message());
  }
  if (Due(contacts_every_)) {
    PublishLocated(stamp, out);
  }
}

void ServeOutputs::PublishLocated(StampParts stamp, const core::EstimatorOutput& out) {
  const std::size_t n = std::min(located_.size(), out.located.size());
  for (std::size_t k = 0; k < n; ++k) {
    const core::LocatedContact& lc = out.located[k];
    LocatedOut& o = *located_[k];
    const bool found = lc.status == core::LocationStatus::kLocated ||
                       lc.status == core::LocationStatus::kAmbiguous;
    // frame_id points at the model's own name of the link (it outlives the writers; the
    // writer only reads it): no copy per sample.
    char* frame = found ? const_cast<char*>(model_.frames()[static_cast<std::size_t>(lc.link)]
                                                 .name.c_str())
                        : empty_;
    const core::Vec3 p = found ? lc.point : core::Vec3::Zero();
    const core::Vec3 f = found ? lc.force : core::Vec3::Zero();
    const core::Vec3 m = p.cross(f);
    o.wrench.header = {{stamp.sec, stamp.nanosec}, frame};
    o.wrench.wrench.force = {f.x(), f.y(), f.z()};
    o.wrench.wrench.torque = {m.x(), m.y(), m.z()};
    o.point.header = {{stamp.sec, stamp.nanosec}, frame};
    o.point.point = {p.x(), p.y(), p.z()};
    (void)o.wrench_writer.Write(o.wrench);
    (void)o.point_writer.Write(o.point);
  }
}

void ServeOutputs::PublishSetpoints(const core::ControlCycle& control,
                                    ServeLog* log) {
  for (std::size_t l = 0; l < setpoint_writers_.size(); ++l) {
    std::span<double> u = setpoint_builders_[l]->data();
    const core::VecX& v = control.joint_voltages(l);
    for (std::size_t i = 0; i < u.size(); ++i) {
      u[i] = v[static_cast<Eigen::Index>(i)];
    }
    if (setpoint_writers_[l].Write(setpoint_builders_[l]->message()) < 0) {
      log->Line(LogKey::kPublish, "cannot publish on %s",
                setpoint_writers_[l].topic_name().c_str());
    }
  }
}

void ServeOutputs::PublishDone(StampParts stamp) {
  done_.stamp = {stamp.sec, stamp.nanosec};
  (void)done_writer_.Write(done_);
}

}  // namespace wbe::service::dds
