#include "wbe/sim/scenario.hpp"

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "wbe/yaml/strict_yaml.hpp"

namespace wbe::sim {

double Program::Value(double t) const {
  const double s = t - start;
  if (s < 0.0 || s > duration) {
    return 0.0;
  }
  switch (type) {
    case Type::kConstant:
    case Type::kStep:
      return offset + amplitude;
    case Type::kSine:
      return offset + amplitude * std::sin(2.0 * M_PI * frequency * s + phase);
    case Type::kChirp: {
      // Linear sweep from `frequency` to `frequency_end` over `duration`.
      const double rate =
          duration > 0.0 && duration < 1e29 ? (frequency_end - frequency) / duration : 0.0;
      return offset +
             amplitude * std::sin(2.0 * M_PI * (frequency * s + 0.5 * rate * s * s) + phase);
    }
  }
  return 0.0;
}

double Push::Scale(double t) const {
  double s = t - start;
  if (s < 0.0) {
    return 0.0;
  }
  if (period > 0.0) {
    const double n = std::floor(s / period);
    if (n >= static_cast<double>(count)) {
      return 0.0;
    }
    s -= n * period;
  }
  if (ramp > 0.0 && s < ramp) {
    return s / ramp;
  }
  const double hold_end = ramp + duration;
  if (s <= hold_end) {
    return 1.0;
  }
  if (ramp > 0.0 && s < hold_end + ramp) {
    return 1.0 - (s - hold_end) / ramp;
  }
  return 0.0;
}

namespace {

std::string Format(double x) {
  std::ostringstream out;
  out << x;
  return out.str();
}

class ScenarioParser {
 public:
  ScenarioParser(const std::string& source, std::filesystem::path relative_to)
      : in_(source), relative_to_(std::move(relative_to)) {}

  Scenario Parse(const std::string& text) {
    const YAML::Node root = in_.Parse(text);
    Scenario s;
    s.source = in_.file();
    s.name = std::filesystem::path(in_.file()).stem().string();
    s.actuators = relative_to_ / ".." / "actuators.yaml";
    if (!root.IsMap()) {
      in_.Fail(root, "", "a scenario is a mapping");
    }
    bool has_duration = false;
    in_.ForEachKey(root, "",
                {"name", "description", "model", "duration", "time_step", "log_every", "base",
                 "initial_pose", "actuators", "passive", "joint_limits", "control", "pushes",
                 "pokes", "contacts", "solver_iterations", "sensors", "truth_frames"},
                [&](const std::string& key, const YAML::Node& v, const std::string& path) {
                  if (key == "name") {
                    s.name = in_.String(v, path);
                  } else if (key == "description") {
                    (void)in_.String(v, path);
                  } else if (key == "model") {
                    s.model = in_.String(v, path);
                  } else if (key == "duration") {
                    s.duration = in_.Positive(v, path);
                    has_duration = true;
                  } else if (key == "time_step") {
                    s.time_step = in_.Positive(v, path);
                    if (s.time_step > 0.01) {
                      in_.Fail(v, path, "at most 0.01 s");
                    }
                  } else if (key == "log_every") {
                    s.log_every = in_.Integer(v, path, 1, std::numeric_limits<int>::max());
                  } else if (key == "base") {
                    ParseBase(v, path, &s);
                  } else if (key == "initial_pose") {
                    in_.ForEachKey(
                        v, path, {},
                        [&](const std::string& joint, const YAML::Node& x, const std::string& p) {
                          s.initial_pose.emplace_back(Name(x, p, joint), in_.Number(x, p));
                        });
                  } else if (key == "actuators") {
                    const std::filesystem::path file = in_.String(v, path);
                    s.actuators = file.is_absolute() ? file : relative_to_ / file;
                  } else if (key == "passive") {
                    s.actuators_enabled = !in_.Bool(v, path);
                  } else if (key == "joint_limits") {
                    s.joint_limits = in_.Bool(v, path);
                  } else if (key == "control") {
                    ParseControl(v, path, &s);
                  } else if (key == "pushes") {
                    in_.ExpectSequence(v, path);
                    for (std::size_t i = 0; i < v.size(); ++i) {
                      s.pushes.push_back(ParsePush(v[i], path + "[" + std::to_string(i) + "]"));
                    }
                  } else if (key == "pokes") {
                    ParsePokes(v, path, &s.pokes);
                  } else if (key == "contacts") {
                    ParseContacts(v, path, &s);
                  } else if (key == "solver_iterations") {
                    s.solver_iterations =
                        in_.Integer(v, path, 1, std::numeric_limits<int>::max());
                  } else if (key == "sensors") {
                    ParseSensors(v, path, &s.sensors);
                  } else {
                    in_.ExpectSequence(v, path);
                    for (std::size_t i = 0; i < v.size(); ++i) {
                      const std::string p = path + "[" + std::to_string(i) + "]";
                      s.truth_frames.push_back(Name(v[i], p, in_.String(v[i], p)));
                    }
                  }
                });
    if (!has_duration) {
      in_.Fail(root, "duration", "a scenario needs a duration [s]");
    }
    if (s.base == Scenario::BaseMode::kStanding && !ground_given_) {
      s.ground = true;  // standing needs something to stand on; `contacts.ground: false` opts out
    }
    return s;
  }

 private:
  Named Name(const YAML::Node& node, const std::string& path, const std::string& name) const {
    return {name, in_.Describe(node, path)};
  }

  void ParseBase(const YAML::Node& v, const std::string& path, Scenario* s) {
    in_.ForEachKey(
        v, path, {"mode", "position", "rpy"},
        [&](const std::string& key, const YAML::Node& x, const std::string& p) {
          if (key == "mode") {
            const std::string mode = in_.String(x, p);
            if (mode == "fixed") {
              s->base = Scenario::BaseMode::kFixed;
            } else if (mode == "standing") {
              s->base = Scenario::BaseMode::kStanding;
            } else if (mode == "floating") {
              s->base = Scenario::BaseMode::kFloating;
            } else {
              in_.Fail(x, p,
                       "unknown base mode '" + mode + "' (expected fixed, standing or floating)");
            }
          } else if (key == "position") {
            s->base_position = in_.Vector<3>(x, p);
          } else {
            s->base_rpy = in_.Vector<3>(x, p);
          }
        });
  }

  Program ParseProgram(const YAML::Node& v, const std::string& path) {
    Program program;
    bool has_type = false;
    in_.ForEachKey(
        v, path,
        {"type", "amplitude", "offset", "frequency", "frequency_end", "phase", "start", "duration"},
        [&](const std::string& key, const YAML::Node& x, const std::string& p) {
          if (key == "type") {
            has_type = true;
            const std::string type = in_.String(x, p);
            if (type == "constant") {
              program.type = Program::Type::kConstant;
            } else if (type == "step") {
              program.type = Program::Type::kStep;
            } else if (type == "sine") {
              program.type = Program::Type::kSine;
            } else if (type == "chirp") {
              program.type = Program::Type::kChirp;
            } else {
              in_.Fail(
                  x, p,
                  "unknown program type '" + type + "' (expected constant, step, sine or chirp)");
            }
          } else if (key == "amplitude") {
            program.amplitude = in_.Number(x, p);
          } else if (key == "offset") {
            program.offset = in_.Number(x, p);
          } else if (key == "frequency") {
            program.frequency = in_.Positive(x, p, true);
          } else if (key == "frequency_end") {
            program.frequency_end = in_.Positive(x, p, true);
          } else if (key == "phase") {
            program.phase = in_.Number(x, p);
          } else if (key == "start") {
            program.start = in_.Positive(x, p, true);
          } else {
            program.duration = in_.Positive(x, p);
          }
        });
    if (!has_type) {
      in_.Fail(v, path + ".type", "a program needs a type");
    }
    return program;
  }

  void ParseControl(const YAML::Node& v, const std::string& path, Scenario* s) {
    in_.ForEachKey(
        v, path, {"pd", "voltages"},
        [&](const std::string& key, const YAML::Node& x, const std::string& p) {
          if (key == "pd") {
            s->pd.enabled = true;
            in_.ForEachKey(x, p, {"joints", "kp", "kd", "gravity_feedforward", "setpoints"},
                        [&](const std::string& k, const YAML::Node& y, const std::string& kp) {
                          if (k == "joints") {
                            in_.ExpectSequence(y, kp);
                            for (std::size_t i = 0; i < y.size(); ++i) {
                              const std::string ip = kp + "[" + std::to_string(i) + "]";
                              s->pd.joints.push_back(Name(y[i], ip, in_.String(y[i], ip)));
                            }
                          } else if (k == "kp") {
                            s->pd.kp = in_.Positive(y, kp, true);
                          } else if (k == "kd") {
                            s->pd.kd = in_.Positive(y, kp, true);
                          } else if (k == "setpoints") {
                            in_.ForEachKey(y, kp, {},
                                           [&](const std::string& joint, const YAML::Node& z,
                                               const std::string& jp) {
                                             s->pd.setpoints.push_back(
                                                 {Name(z, jp, joint), ParseProgram(z, jp)});
                                           });
                          } else {
                            s->pd.gravity_feedforward = in_.Bool(y, kp);
                          }
                        });
          } else {
            in_.ForEachKey(x, p, {},
                        [&](const std::string& motor, const YAML::Node& y, const std::string& mp) {
                          s->voltages.push_back({Name(y, mp, motor), ParseProgram(y, mp)});
                        });
          }
        });
  }

  Push ParsePush(const YAML::Node& v, const std::string& path) {
    Push push;
    bool has_frame = false;
    bool has_count = false;
    YAML::Node period_node;  // a handle (the node outlives the loop)
    bool has_period = false;
    in_.ForEachKey(v, path,
                   {"frame", "point", "force", "moment", "axes", "start", "duration", "ramp",
                    "period", "count"},
                [&](const std::string& key, const YAML::Node& x, const std::string& p) {
                  if (key == "frame") {
                    push.frame = Name(x, p, in_.String(x, p));
                    has_frame = true;
                  } else if (key == "point") {
                    push.point = in_.Vector<3>(x, p);
                  } else if (key == "force") {
                    push.force = in_.Vector<3>(x, p);
                  } else if (key == "moment") {
                    push.moment = in_.Vector<3>(x, p);
                  } else if (key == "axes") {
                    const std::string axes = in_.String(x, p);
                    if (axes != "world" && axes != "frame") {
                      in_.Fail(x, p, "expected 'world' or 'frame', got '" + axes + "'");
                    }
                    push.world_axes = axes == "world";
                  } else if (key == "start") {
                    push.start = in_.Positive(x, p, true);
                  } else if (key == "duration") {
                    push.duration = in_.Positive(x, p, true);
                  } else if (key == "period") {
                    push.period = in_.Positive(x, p);
                    period_node = x;
                    has_period = true;
                  } else if (key == "count") {
                    push.count = in_.Integer(x, p, 1, std::numeric_limits<int>::max());
                    has_count = true;
                  } else {
                    push.ramp = in_.Positive(x, p, true);
                  }
                });
    if (!has_frame) {
      in_.Fail(v, path + ".frame", "a push needs a frame");
    }
    if (has_period) {
      const double one = push.duration + 2.0 * push.ramp;
      if (push.period < one) {
        in_.Fail(period_node, path + ".period",
                 "shorter than one push (duration + 2 ramp = " + Format(one) +
                     " s): the repeats would overlap");
      }
      if (!has_count) {
        push.count = std::numeric_limits<int>::max();
      }
    } else if (has_count && push.count != 1) {
      in_.Fail(v, path + ".count", "a push repeated more than once needs a period");
    }
    return push;
  }

  void ParsePokes(const YAML::Node& v, const std::string& path, Pokes* pokes) {
    bool has_links = false;
    in_.ForEachKey(
        v, path,
        {"links", "per_link", "seed", "force", "cone_deg", "start", "ramp", "hold", "gap",
         "reach"},
        [&](const std::string& key, const YAML::Node& x, const std::string& p) {
          if (key == "links") {
            in_.ExpectSequence(x, p);
            for (std::size_t i = 0; i < x.size(); ++i) {
              const std::string lp = p + "[" + std::to_string(i) + "]";
              pokes->links.push_back(Name(x[i], lp, in_.String(x[i], lp)));
            }
            has_links = !pokes->links.empty();
          } else if (key == "per_link") {
            pokes->per_link = in_.Integer(x, p, 1, 100000);
          } else if (key == "seed") {
            pokes->seed =
                static_cast<std::uint64_t>(in_.Integer(x, p, 0, std::numeric_limits<int>::max()));
          } else if (key == "force") {
            const auto range = in_.Numbers(x, p, 2);
            if (!(range[0] > 0.0 && range[0] <= range[1])) {
              in_.Fail(x, p, "expected [min, max] with 0 < min <= max [N]");
            }
            pokes->force_min = range[0];
            pokes->force_max = range[1];
          } else if (key == "cone_deg") {
            pokes->cone_deg = in_.Positive(x, p, true);
            if (pokes->cone_deg >= 90.0) {
              in_.Fail(x, p, "must be below 90 deg (the force pushes into the surface)");
            }
          } else if (key == "start") {
            pokes->start = in_.Positive(x, p, true);
          } else if (key == "ramp") {
            pokes->ramp = in_.Positive(x, p, true);
          } else if (key == "hold") {
            pokes->hold = in_.Positive(x, p);
          } else if (key == "gap") {
            pokes->gap = in_.Positive(x, p, true);
          } else {
            pokes->reach = in_.Positive(x, p, true);
          }
        });
    if (!has_links || pokes->per_link == 0) {
      in_.Fail(v, path, "pokes need links (a non-empty list) and per_link");
    }
  }

  void ParseContacts(const YAML::Node& v, const std::string& path, Scenario* s) {
    in_.ForEachKey(
        v, path,
        {"ground", "friction", "ground_stiffness", "ground_damping", "link_colliders", "boxes",
         "wall"},
        [&](const std::string& key, const YAML::Node& x, const std::string& p) {
          if (key == "ground") {
            s->ground = in_.Bool(x, p);
            ground_given_ = true;
          } else if (key == "ground_stiffness") {
            s->ground_stiffness = in_.Positive(x, p, true);
          } else if (key == "ground_damping") {
            s->ground_damping = in_.Positive(x, p, true);
          } else if (key == "link_colliders") {
            s->link_colliders = in_.Bool(x, p);
          } else if (key == "friction") {
            s->ground_friction = in_.Positive(x, p);
          } else if (key == "boxes") {
            in_.ExpectSequence(x, p);
            for (std::size_t i = 0; i < x.size(); ++i) {
              const std::string bp = p + "[" + std::to_string(i) + "]";
              BoxCollider box;
              Named frame;
              core::Vec3 position = core::Vec3::Zero();
              core::Vec3 rpy = core::Vec3::Zero();
              bool has_frame = false;
              bool has_size = false;
              in_.ForEachKey(x[i], bp, {"frame", "size", "position", "rpy"},
                          [&](const std::string& k, const YAML::Node& y, const std::string& kp) {
                            if (k == "frame") {
                              frame = Name(y, kp, in_.String(y, kp));
                              has_frame = true;
                            } else if (k == "size") {
                              box.size = in_.Vector<3>(y, kp);
                              has_size = true;
                              if (!(box.size.minCoeff() > 0.0)) {
                                in_.Fail(y, kp, "sizes must be > 0");
                              }
                            } else if (k == "position") {
                              position = in_.Vector<3>(y, kp);
                            } else {
                              rpy = in_.Vector<3>(y, kp);
                            }
                          });
              if (!has_frame || !has_size) {
                in_.Fail(x[i], bp, "a box needs a frame and a size");
              }
              box.frame = frame.name;
              box.X_frame_box = core::Transform::FromXyzRpy(position, rpy);
              s->boxes.emplace_back(frame, box);
            }
          } else {
            CompliantWall wall;
            core::Vec3 position = core::Vec3::Zero();
            core::Vec3 rpy = core::Vec3::Zero();
            in_.ForEachKey(x, p, {"position", "rpy", "size", "stiffness", "damping", "friction"},
                        [&](const std::string& k, const YAML::Node& y, const std::string& kp) {
                          if (k == "position") {
                            position = in_.Vector<3>(y, kp);
                          } else if (k == "rpy") {
                            rpy = in_.Vector<3>(y, kp);
                          } else if (k == "size") {
                            wall.size = in_.Vector<3>(y, kp);
                          } else if (k == "stiffness") {
                            wall.stiffness = in_.Positive(y, kp);
                          } else if (k == "damping") {
                            wall.damping = in_.Positive(y, kp, true);
                          } else {
                            wall.friction = in_.Positive(y, kp, true);
                          }
                        });
            wall.X_world_wall = core::Transform::FromXyzRpy(position, rpy);
            s->wall = wall;
          }
        });
  }

  NoiseSpec ParseNoise(const YAML::Node& v, const std::string& path, int n) {
    NoiseSpec spec = NoiseSpec::Ideal(n);
    in_.ForEachKey(v, path,
                   {"offset", "stddev", "drift", "random_walk", "saturation", "resolution"},
                [&](const std::string& key, const YAML::Node& x, const std::string& p) {
                  core::VecX value(n);
                  if (x.IsSequence()) {
                    const auto values = in_.Numbers(x, p, n);
                    for (int i = 0; i < n; ++i) {
                      value[i] = values[i];
                    }
                  } else {
                    value.setConstant(in_.Number(x, p));
                  }
                  if (key != "offset" && key != "drift" && value.minCoeff() < 0.0) {
                    in_.Fail(x, p, "must be >= 0");
                  }
                  if (key == "offset") {
                    spec.offset = value;
                  } else if (key == "stddev") {
                    spec.stddev = value;
                  } else if (key == "drift") {
                    spec.drift = value;
                  } else if (key == "random_walk") {
                    spec.random_walk = value;
                  } else if (key == "saturation") {
                    spec.saturation = value;
                  } else {
                    spec.resolution = value;
                  }
                });
    return spec;
  }

  void ParseSensors(const YAML::Node& v, const std::string& path, SensorNoise* s) {
    in_.ForEachKey(
        v, path,
        {"seed", "ft", "ft_sensors", "joint_position", "joint_velocity", "joint_acceleration",
         "motor_encoder_counts", "imu", "base"},
        [&](const std::string& key, const YAML::Node& x, const std::string& p) {
          if (key == "seed") {
            const int seed = in_.Integer(x, p, 0, std::numeric_limits<int>::max());
            s->seed = static_cast<std::uint64_t>(seed);
          } else if (key == "ft") {
            s->ft = ParseNoise(x, p, 6);
          } else if (key == "ft_sensors") {
            in_.ForEachKey(x, p, {},
                        [&](const std::string& name, const YAML::Node& y, const std::string& sp) {
                          s->ft_per_sensor.emplace_back(Name(y, sp, name), ParseNoise(y, sp, 6));
                        });
          } else if (key == "joint_position") {
            s->joint_position = ParseNoise(x, p, 1);
          } else if (key == "joint_velocity") {
            s->joint_velocity = ParseNoise(x, p, 1);
          } else if (key == "joint_acceleration") {
            s->joint_acceleration = ParseNoise(x, p, 1);
          } else if (key == "motor_encoder_counts") {
            s->motor_encoder_counts = in_.Positive(x, p, true);
          } else if (key == "imu") {
            in_.ForEachKey(x, p, {"frame", "accelerometer", "gyroscope"},
                        [&](const std::string& k, const YAML::Node& y, const std::string& kp) {
                          if (k == "frame") {
                            s->imu_frame = Name(y, kp, in_.String(y, kp));
                          } else if (k == "accelerometer") {
                            s->accelerometer = ParseNoise(y, kp, 3);
                          } else {
                            s->gyroscope = ParseNoise(y, kp, 3);
                          }
                        });
          } else {
            in_.ForEachKey(x, p, {"accelerometer", "gyroscope"},
                        [&](const std::string& k, const YAML::Node& y, const std::string& kp) {
                          if (k == "accelerometer") {
                            s->base_accelerometer = ParseNoise(y, kp, 3);
                          } else {
                            s->base_gyroscope = ParseNoise(y, kp, 3);
                          }
                        });
          }
        });
  }

  yaml::Reader in_;
  std::filesystem::path relative_to_;
  bool ground_given_ = false;
};

}  // namespace

Scenario ParseScenario(const std::string& yaml, const std::string& source_name,
                       const std::filesystem::path& relative_to) {
  return ScenarioParser(source_name, relative_to).Parse(yaml);
}

Scenario LoadScenario(const std::filesystem::path& file) {
  return ParseScenario(yaml::ReadFile(file.string(), "scenario file"), file.string(),
                       file.parent_path());
}

}  // namespace wbe::sim
