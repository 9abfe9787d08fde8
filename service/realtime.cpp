#include "service/realtime.hpp"

#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>

namespace wbe::service {

namespace {

std::string Refused(const char* what, int error) {
  return std::string(what) + " refused (" + std::strerror(error) + ")";
}

}  // namespace

RealtimeGranted ApplyRealtime(const RealtimeConfig& rt, std::FILE* log, const char* who) {
  RealtimeGranted granted;
  if (!rt.enabled) {
    granted.summary = "off";
    return granted;
  }
  std::string parts;
  const auto add = [&](const std::string& part) {
    parts += parts.empty() ? part : ", " + part;
  };
  if (rt.lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      granted.locked = true;
      add("memory locked");
    } else {
      add(Refused("mlockall", errno));
    }
  }
  if (rt.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    if (rt.cpu < CPU_SETSIZE) {
      CPU_SET(rt.cpu, &set);
    }
    if (rt.cpu < CPU_SETSIZE && sched_setaffinity(0, sizeof(set), &set) == 0) {
      granted.pinned = true;
      add("CPU " + std::to_string(rt.cpu));
    } else {
      add(Refused(("affinity to CPU " + std::to_string(rt.cpu)).c_str(),
                  rt.cpu < CPU_SETSIZE ? errno : EINVAL));
    }
  }
  sched_param param{};
  param.sched_priority = rt.priority;
  if (sched_setscheduler(0, SCHED_FIFO, &param) == 0) {
    granted.fifo = true;
    add("SCHED_FIFO " + std::to_string(rt.priority));
  } else {
    add(Refused(("SCHED_FIFO " + std::to_string(rt.priority)).c_str(), errno));
  }
  granted.summary = parts;
  const bool all = granted.fifo && (granted.locked || !rt.lock_memory) &&
                   (granted.pinned || rt.cpu < 0);
  std::fprintf(log, "%s: real time: %s%s\n", who, parts.c_str(),
               all ? "" : "; running on without what was refused");
  std::fflush(log);
  return granted;
}

}  // namespace wbe::service
