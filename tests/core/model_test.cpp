/// Model structure (model.hpp) on fixtures/tree_with_sensors.urdf: joint order and lookups,
/// merging of fixed joints into bodies, sensor cuts and sub-models, the base option, and the
/// forward kinematics of every frame against an independent URDF reader.

#include "wbe/core/model.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "test_util.hpp"
#include "urdf_reference.hpp"
#include "wbe/core/dynamics.hpp"

namespace wbe::core {
namespace {

using test::AllNear;

constexpr double kTol = 1e-12;

const std::filesystem::path& TreePath() {
  static const std::filesystem::path path = test::FixturePath("tree_with_sensors.urdf");
  return path;
}

Model LoadTree(std::optional<std::vector<std::string>> sensors = std::nullopt,
               const std::string& base = "") {
  ModelOptions options;
  options.sensors = std::move(sensors);
  options.base_link = base;
  return Model::FromUrdfFile(TreePath(), options);
}

TEST(Model, NamesAndSource) {
  const Model model = LoadTree();
  EXPECT_EQ(model.robot_name(), "tree");
  EXPECT_EQ(model.source(), TreePath().string());
  EXPECT_EQ(model.base_link(), "torso");  // the URDF root by default
  EXPECT_EQ(model.frames()[0].name, "torso");
}

TEST(Model, MovingJointsInAlphabeticalOrder) {
  const Model model = LoadTree();
  ASSERT_EQ(model.nq(), 4);
  const std::vector<std::string> expected{"hip", "neck", "shoulder", "wrist"};
  for (int i = 0; i < model.nq(); ++i) {
    EXPECT_EQ(model.joints()[i].name, expected[i]);
    EXPECT_EQ(model.FindJoint(expected[i]), i);
    EXPECT_EQ(model.JointIndexOf(expected[i]), i);
  }
  EXPECT_FALSE(model.FindJoint("palm").has_value()) << "fixed joints are not moving joints";
  const std::string msg = test::ModelErrorMessage([&] { (void)model.JointIndexOf("elbow"); });
  EXPECT_CONTAINS(msg, "'elbow'");
  EXPECT_CONTAINS(msg, "shoulder");  // lists the known names
}

TEST(Model, JointFieldsFromTheUrdf) {
  const Model model = LoadTree();
  const Joint& wrist = model.joints()[model.JointIndexOf("wrist")];
  EXPECT_EQ(wrist.type, JointType::kRevolute);
  EXPECT_EQ(wrist.parent_link, "forearm");
  EXPECT_EQ(wrist.child_link, "hand");
  EXPECT_TRUE(AllNear(wrist.axis_urdf, Vec3::UnitX(), 0.0));
  EXPECT_TRUE(wrist.has_position_limits);
  EXPECT_DOUBLE_EQ(wrist.lower, -1.2);
  EXPECT_DOUBLE_EQ(wrist.upper, 0.9);
  EXPECT_DOUBLE_EQ(wrist.effort_limit, 4.0);
  EXPECT_DOUBLE_EQ(wrist.velocity_limit, 3.0);
  EXPECT_FALSE(wrist.reversed);
  const Joint& neck = model.joints()[model.JointIndexOf("neck")];
  EXPECT_EQ(neck.type, JointType::kContinuous);
  EXPECT_FALSE(neck.has_position_limits);
  const Joint& shoulder = model.joints()[model.JointIndexOf("shoulder")];
  EXPECT_TRUE(AllNear(shoulder.axis_urdf, Vec3(0, 0.6, 0.8), 1e-15));
  EXPECT_EQ(ToString(JointType::kPrismatic), "prismatic");
}

TEST(Model, FramesForEveryLinkIncludingMasslessOnes) {
  const Model model = LoadTree();
  const test::RefUrdf ref = test::ReadUrdf(TreePath());
  for (const auto& [name, link] : ref.links) {
    const auto f = model.FindFrame(name);
    ASSERT_TRUE(f.has_value()) << name;
    EXPECT_EQ(model.frames()[*f].name, name);
    EXPECT_EQ(model.FrameIndexOf(name), *f);
  }
  EXPECT_FALSE(model.FindFrame("nowhere").has_value());
  const std::string msg = test::ModelErrorMessage([&] { (void)model.FrameIndexOf("nowhere"); });
  EXPECT_CONTAINS(msg, "'nowhere'");
}

TEST(Model, BodiesMergeFixedJointsAndKeepSensorCuts) {
  const Model model = LoadTree();
  // base + 4 moving + 2 sensor cuts
  ASSERT_EQ(model.nbodies(), 7);
  EXPECT_EQ(model.bodies()[0].kind, BodyJointKind::kBase);
  EXPECT_EQ(model.bodies()[0].parent, kNone);
  int moving = 0, cuts = 0;
  for (BodyIndex b = 0; b < model.nbodies(); ++b) {
    const Body& body = model.bodies()[b];
    if (b > 0) {
      EXPECT_LT(body.parent, b) << "topological order";
      const auto& siblings = model.bodies()[body.parent].children;
      EXPECT_NE(std::find(siblings.begin(), siblings.end(), b), siblings.end());
    }
    moving += body.kind == BodyJointKind::kMoving;
    cuts += body.kind == BodyJointKind::kSensorCut;
    if (body.kind == BodyJointKind::kMoving) {
      EXPECT_EQ(model.joints()[body.joint].body, b);
    }
    if (body.kind == BodyJointKind::kSensorCut) {
      EXPECT_EQ(model.sensors()[body.sensor].body, b);
    }
  }
  EXPECT_EQ(moving, 4);
  EXPECT_EQ(cuts, 2);
  // torso + pelvis are one body; head + camera; hand + palm_frame; shank + sole.
  auto body_of = [&](const char* link) { return model.frames()[model.FrameIndexOf(link)].body; };
  EXPECT_EQ(body_of("pelvis"), 0);
  EXPECT_EQ(body_of("camera"), body_of("head"));
  EXPECT_EQ(body_of("palm_frame"), body_of("hand"));
  EXPECT_EQ(body_of("sole"), body_of("shank"));
  EXPECT_NE(body_of("forearm"), body_of("upper_arm")) << "arm_ft is selected: a cut";
  const auto& base_links = model.bodies()[0].links;
  EXPECT_NE(std::find(base_links.begin(), base_links.end(), "pelvis"), base_links.end());
}

TEST(Model, CompositeInertiaIsTheSumOfItsLinks) {
  const Model model = LoadTree();
  const test::RefUrdf ref = test::ReadUrdf(TreePath());
  double total = 0.0;
  std::vector<SpatialInertia> expected(model.nbodies());
  for (const auto& [name, link] : ref.links) {
    total += link.mass;
    const Frame& frame = model.frames()[model.FrameIndexOf(name)];
    expected[frame.body] += SpatialInertia::FromComInertia(link.mass, link.com, link.I_com)
                                .ToParent(frame.X_body_frame);
  }
  EXPECT_NEAR(model.total_mass(), total, 1e-12);
  for (BodyIndex b = 0; b < model.nbodies(); ++b) {
    EXPECT_TRUE(AllNear(model.bodies()[b].inertia.Matrix(), expected[b].Matrix(), kTol))
        << model.bodies()[b].name;
    EXPECT_GT(model.bodies()[b].inertia.mass, 0.0);
  }
}

TEST(Model, BodyFrameHasTheJointAxisAlongZ) {
  const Model model = LoadTree();
  for (const Joint& j : model.joints()) {
    const Frame& child = model.frames()[model.FrameIndexOf(j.child_link)];
    ASSERT_EQ(child.body, j.body) << j.name;
    EXPECT_TRUE(AllNear(Vec3(child.X_body_frame.R * j.axis_urdf), Vec3::UnitZ(), 1e-14)) << j.name;
  }
}

TEST(Model, SensorsAndSubModels) {
  const Model model = LoadTree();
  ASSERT_EQ(model.sensors().size(), 2u);
  EXPECT_EQ(model.all_sensor_names(), (std::vector<std::string>{"arm_ft", "leg_ft"}));
  EXPECT_FALSE(model.FindSensor("head_imu").has_value()) << "only force_torque sensors";
  const FtSensor& arm = model.sensors()[model.SensorIndexOf("arm_ft")];
  const FtSensor& leg = model.sensors()[model.SensorIndexOf("leg_ft")];
  EXPECT_EQ(arm.frame_kind, FtFrameKind::kChild);
  EXPECT_EQ(model.frames()[arm.frame].name, "forearm") << "<origin> ignored for frame child";
  EXPECT_EQ(leg.frame_kind, FtFrameKind::kSensor);
  EXPECT_EQ(leg.direction, FtDirection::kChildToParent);
  EXPECT_EQ(leg.parent_link, "thigh");
  EXPECT_EQ(leg.child_link, "shank");
  EXPECT_EQ(leg.joint_name, "leg_ft_joint");
  EXPECT_TRUE(arm.child_is_tree_child);
  EXPECT_TRUE(leg.child_is_tree_child);
  const std::string msg = test::ModelErrorMessage([&] { (void)model.SensorIndexOf("wrist_ft"); });
  EXPECT_CONTAINS(msg, "'wrist_ft'");

  // The sensor frame: the <origin> relative to the child link.
  const Frame& shank = model.frames()[model.FrameIndexOf("shank")];
  const Frame& leg_frame = model.frames()[leg.frame];
  EXPECT_EQ(leg_frame.body, shank.body);
  const Transform X_shank_sensor = shank.X_body_frame.Inverse() * leg_frame.X_body_frame;
  EXPECT_TRUE(AllNear(X_shank_sensor.R, test::RpyRotation(0, 0, M_PI), 1e-15));
  EXPECT_TRUE(AllNear(X_shank_sensor.p, Vec3(0, 0, 0.01), 1e-15));

  ASSERT_EQ(model.submodels().size(), 3u);
  const SubModelIndex trunk = model.SubModelOfFrame(model.FrameIndexOf("torso"));
  const SubModelIndex lower_arm = model.SubModelOfFrame(model.FrameIndexOf("palm_frame"));
  const SubModelIndex lower_leg = model.SubModelOfFrame(model.FrameIndexOf("sole"));
  EXPECT_EQ(model.SubModelOfFrame(model.FrameIndexOf("camera")), trunk);
  EXPECT_EQ(model.SubModelOfFrame(model.FrameIndexOf("upper_arm")), trunk);
  EXPECT_EQ(model.SubModelOfFrame(model.FrameIndexOf("thigh")), trunk);
  EXPECT_EQ(model.SubModelOfFrame(model.FrameIndexOf("forearm")), lower_arm);
  EXPECT_EQ(model.SubModelOfFrame(leg.frame), lower_leg);
  EXPECT_EQ(std::set<int>({trunk, lower_arm, lower_leg}).size(), 3u);
  EXPECT_EQ(arm.parent_side, trunk);
  EXPECT_EQ(arm.child_side, lower_arm);
  EXPECT_EQ(leg.parent_side, trunk);
  EXPECT_EQ(leg.child_side, lower_leg);
  EXPECT_EQ(model.submodels()[trunk].name, "torso");
  EXPECT_EQ(model.submodels()[lower_arm].name, "forearm");
  EXPECT_EQ(model.submodels()[trunk].sensors.size(), 2u);
  for (const auto& boundary : model.submodels()[trunk].sensors) {
    EXPECT_FALSE(boundary.on_child_side);
  }
  ASSERT_EQ(model.submodels()[lower_leg].sensors.size(), 1u);
  EXPECT_EQ(model.submodels()[lower_leg].sensors[0].sensor, model.SensorIndexOf("leg_ft"));
  EXPECT_TRUE(model.submodels()[lower_leg].sensors[0].on_child_side);

  // Partition: every body and every frame in exactly one sub-model, the one it says.
  std::vector<int> body_count(model.nbodies(), 0);
  std::vector<int> frame_count(model.frames().size(), 0);
  for (SubModelIndex s = 0; s < static_cast<int>(model.submodels().size()); ++s) {
    for (BodyIndex b : model.submodels()[s].bodies) {
      ++body_count[b];
      EXPECT_EQ(model.bodies()[b].submodel, s);
    }
    for (FrameIndex f : model.submodels()[s].frames) {
      ++frame_count[f];
      EXPECT_EQ(model.SubModelOfFrame(f), s);
    }
  }
  EXPECT_TRUE(std::all_of(body_count.begin(), body_count.end(), [](int c) { return c == 1; }));
  EXPECT_TRUE(std::all_of(frame_count.begin(), frame_count.end(), [](int c) { return c == 1; }));
}

TEST(Model, SensorSelection) {
  const Model none = LoadTree(std::vector<std::string>{});
  EXPECT_EQ(none.nbodies(), 5);
  EXPECT_EQ(none.submodels().size(), 1u);
  EXPECT_TRUE(none.sensors().empty());
  EXPECT_EQ(none.all_sensor_names().size(), 2u) << "declared sensors are still listed";

  const Model leg_only = LoadTree(std::vector<std::string>{"leg_ft"});
  EXPECT_EQ(leg_only.nbodies(), 6);
  EXPECT_EQ(leg_only.submodels().size(), 2u);
  ASSERT_EQ(leg_only.sensors().size(), 1u);
  EXPECT_FALSE(leg_only.FindSensor("arm_ft").has_value());
  // The unselected sensor's joint is rigid: forearm merges into upper_arm's body.
  EXPECT_EQ(leg_only.frames()[leg_only.FrameIndexOf("forearm")].body,
            leg_only.frames()[leg_only.FrameIndexOf("upper_arm")].body);
  EXPECT_NEAR(leg_only.total_mass(), LoadTree().total_mass(), 1e-12);

  // Same robot, same physics: with no cuts the torques do not change.
  const Model all = LoadTree();
  Data d_all(all), d_none(none);
  const VecX q = test::RandomVector(4, 1.0), dq = test::RandomVector(4, 1.0),
             ddq = test::RandomVector(4, 1.0);
  const BaseMotion base = test::RandomBaseMotion();
  VecX tau_all(4), tau_none(4);
  ASSERT_EQ(Rnea(all, &d_all, q, dq, ddq, base, {}, tau_all), Status::kOk);
  ASSERT_EQ(Rnea(none, &d_none, q, dq, ddq, base, {}, tau_none), Status::kOk);
  EXPECT_TRUE(AllNear(tau_all, tau_none, 1e-12));
  EXPECT_TRUE(AllNear(d_all.base_wrench, d_none.base_wrench, 1e-12));
}

TEST(Model, FramePosesMatchTheUrdf) {
  test::ExpectFramePosesMatchUrdf(LoadTree(), TreePath(), 3, kTol);
}

TEST(Model, AnotherBaseLink) {
  const Model model = LoadTree(std::nullopt, "sole");
  EXPECT_EQ(model.base_link(), "sole");
  EXPECT_EQ(model.frames()[0].name, "sole");
  const Model root = LoadTree();
  ASSERT_EQ(model.nq(), root.nq());
  for (int i = 0; i < model.nq(); ++i) {
    EXPECT_EQ(model.joints()[i].name, root.joints()[i].name) << "order does not depend on base";
  }
  EXPECT_TRUE(model.joints()[model.JointIndexOf("hip")].reversed);
  EXPECT_FALSE(model.joints()[model.JointIndexOf("shoulder")].reversed);
  // The base body holds sole + shank; the leg sensor's child now lies on the base side.
  const FtSensor& leg = model.sensors()[model.SensorIndexOf("leg_ft")];
  EXPECT_FALSE(leg.child_is_tree_child);
  EXPECT_EQ(leg.child_side, model.SubModelOfFrame(model.FrameIndexOf("sole")));
  EXPECT_EQ(leg.parent_side, model.SubModelOfFrame(model.FrameIndexOf("torso")));
  EXPECT_TRUE(model.sensors()[model.SensorIndexOf("arm_ft")].child_is_tree_child);
  EXPECT_NEAR(model.total_mass(), root.total_mass(), 1e-12);
  test::ExpectFramePosesMatchUrdf(model, TreePath(), 3, kTol);
}

TEST(Model, FromStringNamesItsSource) {
  const std::string xml =
      "<robot name=\"one\"><link name=\"a\"><inertial><mass value=\"1\"/>"
      "<inertia ixx=\"1\" iyy=\"1\" izz=\"1\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>"
      "</robot>";
  const Model model = Model::FromUrdfString(xml, {}, "inline.urdf");
  EXPECT_EQ(model.source(), "inline.urdf");
  EXPECT_EQ(model.nq(), 0);
  EXPECT_EQ(model.nbodies(), 1);
  EXPECT_DOUBLE_EQ(model.total_mass(), 1.0);
}

}  // namespace
}  // namespace wbe::core
