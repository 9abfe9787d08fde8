/// A test client for DDS Security (tests/security/security_test.py, docs/security.md): joins a
/// domain with or without an identity, tries to command `wbe serve` (set_mode on a limb, resent
/// every 100 ms) and counts what reaches it: replies to its requests, other replies, estimates
/// (the limb's tau_e) and status samples. Prints one JSON line and exits 0; every failure to
/// join, or to create an endpoint, is reported in that line rather than thrown, because the
/// test expects some identities to be refused.
///
/// Usage: wbe_security_client --domain N [--security DIR] [--limb L] [--mode M] [--seconds S]

#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "service/config.hpp"
#include "service/dds/dds.hpp"
#include "service/dds/serve.hpp"
#include "service/dds/types.hpp"

namespace {

namespace dds = wbe::service::dds;
using nlohmann::ordered_json;

struct Options {
  int domain = -1;
  std::string security;
  std::string limb = "left_arm";
  std::string mode = "torque";
  double seconds = 3.0;
};

Options Parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) {
      throw std::invalid_argument("option " + a + " needs a value");
    }
    const std::string v = argv[++i];
    if (a == "--domain") {
      o.domain = std::stoi(v);
    } else if (a == "--security") {
      o.security = v;
    } else if (a == "--limb") {
      o.limb = v;
    } else if (a == "--mode") {
      o.mode = v;
    } else if (a == "--seconds") {
      o.seconds = std::stod(v);
    } else {
      throw std::invalid_argument("unknown option " + a);
    }
  }
  if (o.domain < 0) {
    throw std::invalid_argument("--domain N is required");
  }
  return o;
}

/// Runs `make`, recording its error in out[key] (null on success).
template <class F>
auto Try(ordered_json* out, const char* key, F make) -> std::optional<decltype(make())> {
  try {
    auto v = make();
    (*out)[key] = nullptr;
    return v;
  } catch (const std::exception& e) {
    (*out)[key] = e.what();
    return std::nullopt;
  }
}

int Run(const Options& o) {
  const wbe::service::Config config = wbe::service::LoadDefaultConfig();
  std::size_t joints = 0;
  for (const auto& limb : config.limbs) {
    if (limb.name == o.limb) {
      joints = limb.joints.size();
    }
  }
  const dds::Topics topics(config.dds, std::vector<std::string>{});
  ordered_json out;
  out["security"] = o.security;
  std::unique_ptr<dds::Participant> participant;
  try {
    participant = std::make_unique<dds::Participant>(o.domain, o.security);
    out["participant_error"] = nullptr;
  } catch (const std::exception& e) {
    out["participant_error"] = e.what();
    std::cout << out.dump() << '\n';
    return 0;
  }
  auto writer = Try(&out, "command_writer_error", [&] {
    return std::make_unique<dds::Writer<dds::msg::Command>>(*participant, topics.command,
                                                            dds::CommandQos());
  });
  auto replies = Try(&out, "reply_reader_error", [&] {
    return std::make_unique<dds::Reader<dds::msg::CommandReply>>(
        *participant, topics.command_reply, dds::CommandQos());
  });
  auto tau = Try(&out, "estimate_reader_error", [&] {
    dds::QosSpec q = dds::OutputQos(config.dds);
    q.depth = 64;
    return std::make_unique<dds::Reader<dds::msg::JointState>>(
        *participant, topics.ExternalTorques(o.limb), q);
  });
  auto status = Try(&out, "status_reader_error", [&] {
    return std::make_unique<dds::Reader<dds::msg::EstimatorStatus>>(*participant, topics.status,
                                                                   dds::StatusQos());
  });

  std::string command = "set_mode";
  std::string limb = o.limb;
  std::string mode = o.mode;
  std::vector<double> gains(o.mode == "torque" ? joints : 0, 0.0);
  dds::msg::Command c{};
  c.request_id = 0x5ec0000 + static_cast<std::uint64_t>(o.domain);
  c.command = command.data();
  c.limb = limb.data();
  c.mode = mode.data();
  c.gains = {static_cast<std::uint32_t>(gains.size()), static_cast<std::uint32_t>(gains.size()),
             gains.data(), false};

  long sent = 0, own_replies = 0, other_replies = 0, estimates = 0, statuses = 0;
  int command_matched = 0;
  bool success = false;
  std::string reason;
  dds::Sample<dds::msg::CommandReply> reply;
  dds::Sample<dds::msg::JointState> tau_sample;
  dds::Sample<dds::msg::EstimatorStatus> status_sample;
  dds_sample_info_t info{};
  const auto start = std::chrono::steady_clock::now();
  auto next_send = start;
  while (std::chrono::steady_clock::now() - start < std::chrono::duration<double>(o.seconds)) {
    const auto now = std::chrono::steady_clock::now();
    if (writer && now >= next_send) {
      command_matched = std::max(command_matched, (*writer)->matched());
      if ((*writer)->Write(c) == DDS_RETCODE_OK) {
        ++sent;
      }
      next_send = now + std::chrono::milliseconds(100);
    }
    while (replies && (*replies)->Take(&reply, &info) == 1) {
      if (reply->request_id == c.request_id) {
        ++own_replies;
        success = reply->success;
        reason = reply->reason != nullptr ? reply->reason : "";
      } else {
        ++other_replies;
      }
    }
    while (tau && (*tau)->Take(&tau_sample, &info) == 1) {
      ++estimates;
    }
    while (status && (*status)->Take(&status_sample, &info) == 1) {
      ++statuses;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  out["commands_sent"] = sent;
  out["command_readers_matched"] = command_matched;
  out["replies"] = own_replies;
  out["other_replies"] = other_replies;
  out["reply_success"] = success;
  out["reply_reason"] = reason;
  out["estimates"] = estimates;
  out["statuses"] = statuses;
  std::cout << out.dump() << '\n';
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return Run(Parse(argc, argv));
  } catch (const std::exception& e) {
    std::cerr << "wbe_security_client: error: " << e.what() << '\n';
    return 2;
  }
}
