#include "wbe/core/actuation.hpp"

#include <algorithm>
#include <stdexcept>

namespace wbe::core {

std::string_view ToString(CouplingKind kind) {
  switch (kind) {
    case CouplingKind::kDirect:
      return "direct";
    case CouplingKind::kShoulder:
      return "shoulder";
    case CouplingKind::kWaist:
      return "waist";
    case CouplingKind::kMatrix:
      return "matrix";
  }
  return "?";
}

MatX ShoulderCouplingMatrix(double r) {
  MatX T(3, 3);
  T << 1.0, 0.0, 0.0,  //
      -r, r, 0.0,      //
      -2.0 * r, r, r;
  return T;
}

MatX WaistCouplingMatrix(double r) {
  MatX T(2, 2);
  T << r, r,  //
      -r, r;
  return T;
}

std::vector<MotorGroupSpec> MotorGroupsFor(const ActuationSpec& spec,
                                           const std::vector<std::string>& joints) {
  const auto in_set = [&](const std::string& joint) {
    return std::find(joints.begin(), joints.end(), joint) != joints.end();
  };
  std::vector<MotorGroupSpec> out;
  std::vector<std::string> grouped;
  for (const MotorGroupSpec& group : spec.groups) {
    const auto inside = std::count_if(group.joints.begin(), group.joints.end(), in_set);
    if (inside == 0) {
      continue;
    }
    if (inside != static_cast<std::ptrdiff_t>(group.joints.size())) {
      throw std::invalid_argument(spec.source + ": motor group '" + group.name +
                                  "' couples a controlled joint with a joint outside the set");
    }
    grouped.insert(grouped.end(), group.joints.begin(), group.joints.end());
    out.push_back(group);
  }
  for (const std::string& joint : joints) {
    if (std::find(grouped.begin(), grouped.end(), joint) != grouped.end()) {
      continue;
    }
    MotorGroupSpec group;
    group.name = joint;
    group.joints = {joint};
    group.motor_names = {joint};
    group.motors = {spec.default_motor};
    for (const ActuationSpec::DirectMotor& direct : spec.direct) {
      if (direct.joint == joint) {
        group.motors = {direct.motor};
        group.where = direct.where;
      }
    }
    group.T = MatX::Identity(1, 1);
    out.push_back(std::move(group));
  }
  return out;
}

}  // namespace wbe::core
