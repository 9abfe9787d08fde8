/// A subscriber for the fault tests (tests/faults/subscriber_faults_test.py, docs/faults.md):
/// one participant with a reader on every per-limb tau_e topic, the joint torques, every
/// contact and the status of `wbe serve`, either taking every sample (`--take always`, a
/// normal client) or never taking one (`--take never`: the readers fill up and stay full; with
/// `--keep-all` they are reliable KEEP_ALL readers, the worst case for a reliable writer).
/// Prints "ready" once its readers exist, runs until SIGINT/SIGTERM, then prints the samples it
/// took.
///
/// `--one-topic`: only the left arm's tau_e (a viewer of one limb).
///
/// Usage: wbe_fault_subscriber --domain N --take always|never [--keep-all] [--one-topic]

#include <csignal>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "service/config.hpp"
#include "service/dds/dds.hpp"
#include "service/dds/serve.hpp"
#include "service/dds/types.hpp"
#include "service/model_loading.hpp"
#include "service/signals.hpp"

namespace {

namespace dds = wbe::service::dds;

/// A raw Cyclone reader (this tool needs KEEP_ALL, which dds::QosSpec does not offer).
dds_entity_t RawReader(dds_entity_t participant, const dds_topic_descriptor_t* desc,
                       const std::string& name, bool keep_all) {
  const dds_entity_t topic = dds_create_topic(participant, desc, name.c_str(), nullptr, nullptr);
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  if (keep_all) {
    dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
  } else {
    dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
  }
  const dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(qos, 1, &xcdr1);
  const dds_entity_t reader =
      topic < 0 ? topic : dds_create_reader(participant, topic, qos, nullptr);
  dds_delete_qos(qos);
  if (reader < 0) {
    throw std::runtime_error("cannot create a reader on " + name + ": " +
                             std::string(dds::Retcode(reader)));
  }
  return reader;
}

int Run(int argc, char** argv) {
  int domain = -1;
  bool take = true;
  bool keep_all = false;
  bool one_topic = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--keep-all") {
      keep_all = true;
    } else if (a == "--one-topic") {
      one_topic = true;
    } else if (a == "--domain" && i + 1 < argc) {
      domain = std::stoi(argv[++i]);
    } else if (a == "--take" && i + 1 < argc) {
      const std::string v = argv[++i];
      if (v != "always" && v != "never") {
        throw std::invalid_argument("--take always|never, got " + v);
      }
      take = v == "always";
    } else {
      throw std::invalid_argument(
          "usage: --domain N --take always|never [--keep-all] [--one-topic]");
    }
  }
  const wbe::service::StopSignals signals;
  const wbe::service::Config config = wbe::service::LoadDefaultConfig();
  const wbe::core::Model model = wbe::core::Model::FromUrdfFile(
      wbe::service::ResolveModelPath(config), wbe::service::MakeModelOptions(config));
  const dds::Topics topics(config.dds, model);
  const dds::Participant participant(domain);
  std::vector<dds_entity_t> readers;
  const auto* joint_state = dds::Type<dds::msg::JointState>::Descriptor();
  for (const auto& limb : config.limbs) {
    if (!one_topic || limb.name == "left_arm") {
      readers.push_back(RawReader(participant.handle(), joint_state,
                                  topics.ExternalTorques(limb.name), keep_all));
    }
  }
  if (!one_topic) {
    readers.push_back(
        RawReader(participant.handle(), joint_state, topics.joint_torques, keep_all));
    readers.push_back(RawReader(participant.handle(),
                                dds::Type<dds::msg::EstimatorStatus>::Descriptor(),
                                topics.status, keep_all));
    for (const auto& c :
         config.estimator.contacts.value_or(std::vector<wbe::service::ContactConfig>{})) {
      readers.push_back(RawReader(participant.handle(),
                                  dds::Type<dds::msg::WrenchStamped>::Descriptor(),
                                  topics.Contact(c.frame), keep_all));
    }
  }
  std::printf("ready\n");
  std::fflush(stdout);
  long taken = 0;
  void* buffers[64] = {};
  dds_sample_info_t infos[64];
  // A taking subscriber wakes on data (as a real client does), not by polling.
  const dds_entity_t waitset = dds_create_waitset(participant.handle());
  for (const dds_entity_t r : readers) {
    (void)dds_waitset_attach(waitset, dds_create_readcondition(r, DDS_ANY_STATE), r);
  }
  while (!wbe::service::StopRequested()) {
    if (!take) {
      dds_sleepfor(DDS_MSECS(50));
      continue;
    }
    (void)dds_waitset_wait(waitset, nullptr, 0, DDS_MSECS(50));
    for (const dds_entity_t r : readers) {
      const dds_return_t n = dds_take(r, buffers, infos, 64, 64);
      if (n > 0) {
        taken += n;
        (void)dds_return_loan(r, buffers, n);
      }
      for (void*& b : buffers) {
        b = nullptr;
      }
    }
  }
  std::printf("taken %ld\n", taken);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return Run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "wbe_fault_subscriber: error: %s\n", e.what());
    return 2;
  }
}
