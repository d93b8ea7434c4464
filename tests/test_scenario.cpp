// Scenario files: parsing, defaults, examples, round trip, overrides, validation messages, numeric
// key access.
#include <slvs/scenario/scenario.hpp>
#include <slvs/scenario/scenario_toml.hpp>

#include "scenario_builders.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace slvs {
namespace {

const std::filesystem::path kScenarioDir = std::filesystem::path(SLVS_SOURCE_DIR) / "scenarios";

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

template <class A, class B>
::testing::AssertionResult same_matrix(const char* what, const A& a, const B& b) {
  if (a.rows() == b.rows() && a.cols() == b.cols() && a == b) {
    return ::testing::AssertionSuccess();
  }
  Eigen::IOFormat fmt(17, 0, ", ", "; ", "", "", "[", "]");
  return ::testing::AssertionFailure() << what << ": " << a.format(fmt) << " != " << b.format(fmt);
}

#define EXPECT_SAME(field) EXPECT_TRUE(same_matrix(#field, a.field, b.field))

// Every field, exactly.
void expect_equal(const Scenario& a, const Scenario& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.camera.width, b.camera.width);
  EXPECT_EQ(a.camera.height, b.camera.height);
  EXPECT_EQ(a.camera.fx, b.camera.fx);
  EXPECT_EQ(a.camera.fy, b.camera.fy);
  EXPECT_EQ(a.camera.u0, b.camera.u0);
  EXPECT_EQ(a.camera.v0, b.camera.v0);
  EXPECT_EQ(a.camera.k1, b.camera.k1);
  EXPECT_EQ(a.camera.k2, b.camera.k2);

  EXPECT_EQ(a.sensor.layout, b.sensor.layout);
  EXPECT_EQ(a.sensor.half_width, b.sensor.half_width);
  ASSERT_EQ(a.sensor.lasers.size(), b.sensor.lasers.size());
  for (std::size_t i = 0; i < a.sensor.lasers.size(); ++i) {
    EXPECT_SAME(sensor.lasers[i].origin);
    EXPECT_SAME(sensor.lasers[i].direction);
  }

  EXPECT_EQ(a.surface.type, b.surface.type);
  EXPECT_SAME(surface.normal);
  EXPECT_SAME(surface.point);
  EXPECT_SAME(surface.center);
  EXPECT_EQ(a.surface.radius, b.surface.radius);
  EXPECT_SAME(surface.axis);
  EXPECT_SAME(surface.major_direction);
  EXPECT_SAME(surface.radii);
  EXPECT_SAME(surface.Q);
  EXPECT_SAME(surface.q);
  EXPECT_EQ(a.surface.q0, b.surface.q0);

  EXPECT_EQ(a.task.features, b.task.features);
  EXPECT_EQ(a.task.desired_depth, b.task.desired_depth);
  EXPECT_EQ(a.task.desired, b.task.desired);
  EXPECT_SAME(task.initial_position);
  EXPECT_SAME(task.initial_rotation_deg);
  EXPECT_EQ(a.task.point_coordinates, b.task.point_coordinates);
  ASSERT_EQ(a.task.desired_position.has_value(), b.task.desired_position.has_value());
  if (a.task.desired_position) {
    EXPECT_SAME(task.desired_position.value());
  }
  ASSERT_EQ(a.task.desired_rotation_deg.has_value(), b.task.desired_rotation_deg.has_value());
  if (a.task.desired_rotation_deg) {
    EXPECT_SAME(task.desired_rotation_deg.value());
  }
  ASSERT_EQ(a.task.points.size(), b.task.points.size());
  for (std::size_t i = 0; i < a.task.points.size(); ++i) EXPECT_SAME(task.points[i]);
  EXPECT_EQ(a.task.depth, b.task.depth);
  EXPECT_EQ(a.task.depth_value, b.task.depth_value);

  EXPECT_EQ(a.controller.gain, b.controller.gain);
  EXPECT_EQ(a.controller.interaction, b.controller.interaction);
  EXPECT_EQ(a.controller.dof, b.controller.dof);
  EXPECT_EQ(a.controller.gain_at_zero, b.controller.gain_at_zero);
  EXPECT_EQ(a.controller.gain_slope_at_zero, b.controller.gain_slope_at_zero);
  EXPECT_EQ(a.controller.max_linear_speed, b.controller.max_linear_speed);
  EXPECT_EQ(a.controller.max_angular_speed, b.controller.max_angular_speed);
  EXPECT_EQ(a.controller.singular_threshold, b.controller.singular_threshold);

  EXPECT_SAME(errors.sensor_rotation_deg);
  EXPECT_SAME(errors.sensor_translation);
  ASSERT_EQ(a.errors.lasers.size(), b.errors.lasers.size());
  for (std::size_t i = 0; i < a.errors.lasers.size(); ++i) {
    EXPECT_SAME(errors.lasers[i].rotation_deg);
    EXPECT_SAME(errors.lasers[i].translation);
  }
  EXPECT_EQ(a.errors.fx_scale, b.errors.fx_scale);
  EXPECT_EQ(a.errors.fy_scale, b.errors.fy_scale);
  EXPECT_EQ(a.errors.u0_offset, b.errors.u0_offset);
  EXPECT_EQ(a.errors.v0_offset, b.errors.v0_offset);
  EXPECT_SAME(errors.hand_eye_rotation_deg);

  EXPECT_EQ(a.simulation.mode, b.simulation.mode);
  EXPECT_EQ(a.simulation.t_final, b.simulation.t_final);
  EXPECT_EQ(a.simulation.period, b.simulation.period);
  EXPECT_EQ(a.simulation.rtol, b.simulation.rtol);
  EXPECT_EQ(a.simulation.atol, b.simulation.atol);
  EXPECT_EQ(a.simulation.tolerance, b.simulation.tolerance);
  EXPECT_EQ(a.simulation.max_steps, b.simulation.max_steps);
}

#undef EXPECT_SAME

// `f` throws a ScenarioError whose message starts with `prefix` and is one line.
::testing::AssertionResult throws_error(const std::function<void()>& f, const std::string& prefix) {
  try {
    f();
  } catch (const ScenarioError& e) {
    const std::string message = e.what();
    if (message.rfind(prefix, 0) != 0) {
      return ::testing::AssertionFailure()
             << "message \"" << message << "\" does not start with \"" << prefix << "\"";
    }
    if (message.find('\n') != std::string::npos) {
      return ::testing::AssertionFailure() << "message is not one line: \"" << message << "\"";
    }
    return ::testing::AssertionSuccess() << message;
  } catch (const std::exception& e) {
    return ::testing::AssertionFailure() << "threw another exception: " << e.what();
  }
  return ::testing::AssertionFailure() << "did not throw";
}

::testing::AssertionResult parse_fails(const std::string& text, const std::string& prefix,
                                       const std::vector<std::string>& overrides = {}) {
  return throws_error([&] { parse_scenario(text, overrides); }, prefix);
}

// The default text with overrides (the usual way to make one bad key).
::testing::AssertionResult override_fails(const std::string& override_text,
                                          const std::string& prefix) {
  return throws_error([&] { parse_scenario(default_scenario_toml(), {override_text}); }, prefix);
}

// ---------------------------------------------------------------------------------------------

TEST(Scenario, EmptyTextGivesStructDefaults) {
  const Scenario s = parse_scenario("");
  expect_equal(s, Scenario{});
}

TEST(Scenario, DefaultFileValues) {
  const Scenario s = parse_scenario(default_scenario_toml());
  EXPECT_EQ(s.name, "default");
  EXPECT_EQ(s.camera.width, 640);
  EXPECT_EQ(s.camera.height, 480);
  EXPECT_EQ(s.camera.fx, 800.0);
  EXPECT_EQ(s.camera.fy, 800.0);
  EXPECT_EQ(s.camera.u0, 320.0);
  EXPECT_EQ(s.camera.v0, 240.0);
  EXPECT_EQ(s.sensor.layout, SensorLayout::kCross);
  EXPECT_EQ(s.sensor.half_width, 0.1);
  EXPECT_TRUE(s.sensor.lasers.empty());
  EXPECT_EQ(s.surface.type, SurfaceType::kPlane);
  EXPECT_EQ(s.surface.normal, Eigen::Vector3d::UnitZ());
  EXPECT_EQ(s.surface.point, Eigen::Vector3d::Zero());
  EXPECT_EQ(s.task.features, FeatureSetKind::kDecoupled);
  EXPECT_EQ(s.task.desired_depth, 0.6);
  EXPECT_EQ(s.task.desired, DesiredSource::kTaught);
  EXPECT_EQ(s.task.initial_position, Eigen::Vector3d(0.05, -0.03, -1.0));
  EXPECT_EQ(s.task.initial_rotation_deg, Eigen::Vector3d(20.0, -15.0, 0.0));
  EXPECT_FALSE(s.task.desired_position.has_value());
  EXPECT_FALSE(s.task.desired_rotation_deg.has_value());
  EXPECT_EQ(s.controller.gain, 1.0);
  EXPECT_EQ(s.controller.interaction, InteractionChoice::kDesired);
  EXPECT_EQ(s.controller.dof, ControlledDof::kPlane);
  EXPECT_EQ(s.errors.sensor_rotation_deg, Eigen::Vector3d::Zero());
  EXPECT_EQ(s.errors.sensor_translation, Eigen::Vector3d::Zero());
  EXPECT_EQ(s.errors.fx_scale, 1.0);
  EXPECT_EQ(s.errors.u0_offset, 0.0);
  EXPECT_TRUE(s.errors.lasers.empty());
  EXPECT_EQ(s.simulation.mode, SimulationMode::kContinuous);
  EXPECT_EQ(s.simulation.t_final, 20.0);
  EXPECT_EQ(s.simulation.period, 0.04);
  EXPECT_EQ(s.simulation.rtol, 1e-8);
  EXPECT_EQ(s.simulation.atol, 1e-10);
  EXPECT_EQ(s.simulation.tolerance, 1e-6);
}

TEST(Scenario, EmbeddedDefaultEqualsFile) {
  const std::string file = read_text(kScenarioDir / "default.toml");
  ASSERT_FALSE(file.empty());
  EXPECT_EQ(std::string(default_scenario_toml()), file);
}

TEST(Scenario, EveryExampleFileParsesAndRoundTrips) {
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kScenarioDir)) {
    if (entry.path().extension() != ".toml") continue;
    SCOPED_TRACE(entry.path().string());
    Scenario s;
    ASSERT_NO_THROW(s = load_scenario_file(entry.path()));
    expect_equal(parse_scenario(scenario_to_toml(s)), s);
    ++count;
  }
  EXPECT_GE(count, 5);
}

TEST(Scenario, ExampleFileContents) {
  const Scenario robust = load_scenario_file(kScenarioDir / "misaligned_robust.toml");
  EXPECT_EQ(robust.task.features, FeatureSetKind::kRobust);
  EXPECT_EQ(robust.task.desired, DesiredSource::kModel);
  EXPECT_EQ(robust.errors.sensor_rotation_deg, Eigen::Vector3d(2, 1, 0));
  EXPECT_EQ(robust.errors.sensor_translation, Eigen::Vector3d(0.01, 0, 0));
  EXPECT_EQ(robust.errors.u0_offset, 15.0);

  const Scenario sphere = load_scenario_file(kScenarioDir / "sphere_points.toml");
  EXPECT_EQ(sphere.surface.type, SurfaceType::kSphere);
  EXPECT_EQ(sphere.surface.radius, 2.0);
  EXPECT_EQ(sphere.surface.center, Eigen::Vector3d(0, 0, 2));
  EXPECT_EQ(sphere.task.features, FeatureSetKind::kPoints);

  const Scenario object = load_scenario_file(kScenarioDir / "object_points.toml");
  EXPECT_EQ(object.task.features, FeatureSetKind::kObjectPoints);
  ASSERT_EQ(object.task.points.size(), 4u);
  for (const auto& p : object.task.points) {
    EXPECT_EQ(p.z(), 0.0);
    EXPECT_EQ(std::abs(p.x()), 0.1);
    EXPECT_EQ(std::abs(p.y()), 0.1);
  }
  EXPECT_EQ(object.task.desired_position.value(), Eigen::Vector3d(0, 0, -0.6));
  EXPECT_EQ(object.task.desired_rotation_deg.value(), Eigen::Vector3d::Zero());
  EXPECT_EQ(object.task.depth, DepthChoice::kDesired);
  EXPECT_EQ(object.controller.dof, ControlledDof::kAll);

  const Scenario discrete = load_scenario_file(kScenarioDir / "discrete.toml");
  Scenario expected = parse_scenario(default_scenario_toml());
  expected.name = "discrete";
  expected.simulation.mode = SimulationMode::kDiscrete;
  expected.simulation.period = 0.04;
  expect_equal(discrete, expected);
}

using testing::rich_scenario;

TEST(Scenario, RichFileValues) {
  const Scenario s = rich_scenario();
  EXPECT_EQ(s.name, "rich \"one\" \\ test");
  // The enum values the file names ("explicit", "hyperbolic_cylinder", ...).
  EXPECT_EQ(s.sensor.layout, SensorLayout::kExplicit);
  EXPECT_EQ(s.sensor.lasers.size(), 3u);
  EXPECT_NEAR(s.sensor.lasers[1].direction.norm(), 1.0, 1e-15);
  EXPECT_NEAR(s.sensor.lasers[1].direction.y() / s.sensor.lasers[1].direction.z(), 3.0 / 7.0,
              1e-15);
  EXPECT_EQ(s.surface.type, SurfaceType::kHyperbolicCylinder);
  EXPECT_NEAR(s.surface.normal.norm(), 1.0, 1e-15);
  EXPECT_NEAR(s.surface.axis.norm(), 1.0, 1e-15);
  EXPECT_NEAR(s.surface.major_direction.norm(), 1.0, 1e-15);
  EXPECT_EQ(s.surface.Q(0, 1), 0.2);
  EXPECT_EQ(s.task.features, FeatureSetKind::kPoints);
  EXPECT_EQ(s.task.desired, DesiredSource::kModel);
  EXPECT_EQ(s.task.point_coordinates, PointCoordinates::kEpipolar);
  EXPECT_EQ(s.task.depth, DepthChoice::kConstant);
  EXPECT_EQ(s.task.depth_value, 0.55);
  EXPECT_EQ(s.task.points.size(), 2u);
  EXPECT_EQ(s.controller.interaction, InteractionChoice::kMean);
  EXPECT_EQ(s.controller.dof, ControlledDof::kAll);
  EXPECT_EQ(s.errors.u0_offset, 15.0);  // integer accepted where a float is expected
  EXPECT_EQ(s.simulation.mode, SimulationMode::kDiscrete);
  EXPECT_EQ(s.simulation.max_steps, 5000);
}

TEST(Scenario, RoundTripEqualsOriginal) {
  const Scenario s = rich_scenario();
  const std::string text = scenario_to_toml(s);
  expect_equal(parse_scenario(text), s);
  // Writing is deterministic and stable.
  EXPECT_EQ(scenario_to_toml(parse_scenario(text)), text);
  // Every key is written.
  for (const char* key :
       {"width", "k2", "half_width", "origin", "direction", "major_direction", "radii", "Q", "q0",
        "point_coordinates", "desired_position", "depth", "position", "gain_slope_at_zero",
        "singular_threshold", "rotation_deg", "hand_eye_rotation_deg", "max_steps"}) {
    EXPECT_NE(text.find(std::string("\n") + key + " = "), std::string::npos) << key;
  }
  expect_equal(parse_scenario(scenario_to_toml(Scenario{})), Scenario{});
}

TEST(Scenario, RoundTripRandomNumbersExactly) {
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto any = [&] { return std::ldexp(unit(rng) - 0.5, static_cast<int>(unit(rng) * 40) - 20); };
  for (int trial = 0; trial < 50; ++trial) {
    Scenario s = rich_scenario();
    s.camera.u0 = any();
    s.camera.k1 = any();
    s.task.desired_depth = std::abs(any()) + 1e-3;
    s.task.initial_position = Eigen::Vector3d(any(), any(), any());
    s.task.points[0] = Eigen::Vector3d(any(), any(), any());
    s.surface.q0 = any();
    s.surface.Q(1, 2) = s.surface.Q(2, 1) = any();
    s.sensor.lasers[2].direction = Eigen::Vector3d(any(), any(), 1.0);
    s.errors.sensor_rotation_deg = Eigen::Vector3d(any(), any(), any()) * 1e3;
    s.simulation.atol = std::abs(any()) * 1e-9 + 1e-300;
    validate_scenario(s);
    expect_equal(parse_scenario(scenario_to_toml(s)), s);
  }
}

TEST(Scenario, ValidateIsIdempotentOnDirections) {
  Scenario s;
  s.surface.normal = Eigen::Vector3d(1, 1, 1);
  s.surface.axis = Eigen::Vector3d(0.3, 0.7, -0.1);
  validate_scenario(s);
  Scenario again = s;
  validate_scenario(again);
  expect_equal(again, s);
}

// ---------------------------------------------------------------------------------------------
// Overrides

TEST(ScenarioOverrides, ScalarArrayStringAndInteger) {
  const Scenario s =
      parse_scenario(default_scenario_toml(),
                     {"task.desired_depth=0.5", "camera.width = 800", "task.features=\"points\"",
                      "task.initial_position=[1,2,-3]", "simulation.mode=\"discrete\""});
  EXPECT_EQ(s.task.desired_depth, 0.5);
  EXPECT_EQ(s.camera.width, 800);
  EXPECT_EQ(s.task.features, FeatureSetKind::kPoints);
  EXPECT_EQ(s.task.initial_position, Eigen::Vector3d(1, 2, -3));
  EXPECT_EQ(s.simulation.mode, SimulationMode::kDiscrete);
  EXPECT_EQ(s.name, "default");
}

TEST(ScenarioOverrides, LaterOverrideWinsAndTablesAreCreated) {
  const Scenario s = parse_scenario("", {"controller.gain=2", "controller.gain=3", "name=\"x\""});
  EXPECT_EQ(s.controller.gain, 3.0);
  EXPECT_EQ(s.name, "x");
}

TEST(ScenarioOverrides, ArrayElement) {
  // Present in the text.
  Scenario s = parse_scenario(default_scenario_toml(), {"errors.sensor_rotation_deg[1]=2.5"});
  EXPECT_EQ(s.errors.sensor_rotation_deg, Eigen::Vector3d(0, 2.5, 0));
  s = parse_scenario(default_scenario_toml(), {"task.initial_position[2]=-2"});
  EXPECT_EQ(s.task.initial_position, Eigen::Vector3d(0.05, -0.03, -2.0));
  // Absent from the text: starts from the default value.
  s = parse_scenario("", {"errors.sensor_translation[0]=0.01", "surface.radii[1]=3"});
  EXPECT_EQ(s.errors.sensor_translation, Eigen::Vector3d(0.01, 0, 0));
  EXPECT_EQ(s.surface.radii, Eigen::Vector2d(1, 3));
  // Matrix elements (both sides of the symmetric pair).
  s = parse_scenario("", {"surface.Q[0][1]=0.5", "surface.Q[1][0]=0.5"});
  EXPECT_EQ(s.surface.Q(0, 1), 0.5);
  EXPECT_EQ(s.surface.Q(1, 0), 0.5);
}

TEST(ScenarioOverrides, ArrayOfTablesElement) {
  const std::string text = scenario_to_toml(rich_scenario());
  Scenario s = parse_scenario(text, {"sensor.laser[2].origin=[0.3, 0.2, 0.1]"});
  EXPECT_EQ(s.sensor.lasers[2].origin, Eigen::Vector3d(0.3, 0.2, 0.1));
  s = parse_scenario(text, {"sensor.laser[0].origin[1]=0.05"});
  EXPECT_EQ(s.sensor.lasers[0].origin, Eigen::Vector3d(0.1, 0.05, 0.0));
  s = parse_scenario(text, {"task.point[1].position=[4,5,6]", "errors.laser[2].translation[2]=1"});
  EXPECT_EQ(s.task.points[1], Eigen::Vector3d(4, 5, 6));
  EXPECT_EQ(s.errors.lasers[2].translation, Eigen::Vector3d(0, 0, 1));
  // A whole array of (inline) tables.
  s = parse_scenario(default_scenario_toml(),
                     {"sensor.layout=\"explicit\"",
                      "sensor.laser=[{origin=[0.1,0,0], direction=[0,0,2]}, {origin=[0,0.1,0]},"
                      " {origin=[-0.1,0,0]}]"});
  ASSERT_EQ(s.sensor.lasers.size(), 3u);
  EXPECT_EQ(s.sensor.lasers[0].direction, Eigen::Vector3d::UnitZ());
  EXPECT_EQ(s.sensor.lasers[2].origin, Eigen::Vector3d(-0.1, 0, 0));
}

TEST(ScenarioOverrides, DepthNumberAndName) {
  const std::string text = read_text(kScenarioDir / "object_points.toml");
  Scenario s = parse_scenario(text, {"task.depth=0.3"});
  EXPECT_EQ(s.task.depth, DepthChoice::kConstant);
  EXPECT_EQ(s.task.depth_value, 0.3);
  s = parse_scenario(text, {"task.depth=\"true\""});
  EXPECT_EQ(s.task.depth, DepthChoice::kTrue);
  EXPECT_EQ(s.task.depth_value, 0.0);
}

TEST(ScenarioOverrides, Malformed) {
  EXPECT_TRUE(override_fails("task.desired_depth", "override \"task.desired_depth\": "));
  EXPECT_TRUE(override_fails("=0.5", "override \"=0.5\": empty key"));
  EXPECT_TRUE(override_fails("task.desired_depth=", "override \"task.desired_depth=\": "));
  EXPECT_TRUE(override_fails("task.desired_depth=abc", "override \"task.desired_depth=abc\": "));
  EXPECT_TRUE(override_fails("task.desired_depth=1 2", "override \"task.desired_depth=1 2\": "));
  EXPECT_TRUE(override_fails("errors.sensor_rotation_deg[3]=1",
                             "override \"errors.sensor_rotation_deg[3]=1\": index 3 out of range"));
  EXPECT_TRUE(override_fails("sensor.laser[0].origin=[0,0,0]",
                             "override \"sensor.laser[0].origin=[0,0,0]\": "));
  EXPECT_TRUE(override_fails("camera.fx[0]=1", "override \"camera.fx[0]=1\": "));
  EXPECT_TRUE(override_fails("camera.fx.x=1", "override \"camera.fx.x=1\": "));
  EXPECT_TRUE(override_fails("camera..fx=1", "override \"camera..fx=1\": "));
  EXPECT_TRUE(override_fails("camera.fx[a]=1", "override \"camera.fx[a]=1\": "));
  EXPECT_TRUE(override_fails("task.desired_position[0]=1", "override "));
  // Well-formed overrides whose value is then rejected by validation name the key.
  EXPECT_TRUE(override_fails("task.desired_depth=-0.5", "task.desired_depth: must be > 0"));
  EXPECT_TRUE(override_fails("controller.gian=0.5", "controller.gian: unknown key"));
}

// ---------------------------------------------------------------------------------------------
// Validation

TEST(ScenarioValidation, ExactMessages) {
  try {
    parse_scenario("[task]\ndesired_depth = -0.5\n");
    FAIL() << "no throw";
  } catch (const ScenarioError& e) {
    EXPECT_STREQ(e.what(), "task.desired_depth: must be > 0, got -0.5");
  }
  try {
    parse_scenario("[camera]\nfx = nan\n");
    FAIL() << "no throw";
  } catch (const ScenarioError& e) {
    EXPECT_STREQ(e.what(), "camera.fx: must be a finite number, got nan");
  }
  try {
    parse_scenario("[surface]\ntype = \"cone\"\n");
    FAIL() << "no throw";
  } catch (const ScenarioError& e) {
    EXPECT_STREQ(e.what(),
                 "surface.type: unknown value \"cone\" (expected one of: plane, sphere, "
                 "elliptic_cylinder, hyperbolic_cylinder, quadric)");
  }
}

struct BadInput {
  const char* text;
  const char* prefix;
};

TEST(ScenarioValidation, RangesAndFiniteness) {
  const BadInput cases[] = {
      {"[camera]\nwidth = 0", "camera.width: must be >= 1"},
      {"[camera]\nheight = -480", "camera.height: must be >= 1"},
      {"[camera]\nfx = 0", "camera.fx: must be > 0"},
      {"[camera]\nfy = -800.0", "camera.fy: must be > 0"},
      {"[camera]\nfx = inf", "camera.fx: must be a finite number, got inf"},
      {"[camera]\nu0 = -inf", "camera.u0: must be a finite number, got -inf"},
      {"[camera]\nv0 = nan", "camera.v0: must be a finite number, got nan"},
      {"[camera]\nk1 = nan", "camera.k1: must be a finite number"},
      {"[sensor]\nhalf_width = 0", "sensor.half_width: must be > 0"},
      {"[surface]\ntype = \"sphere\"\nradius = 0", "surface.radius: must be > 0"},
      {"[surface]\ntype = \"elliptic_cylinder\"\nradii = [1.0, -2.0]",
       "surface.radii[1]: must be > 0"},
      {"[surface]\npoint = [0, nan, 0]", "surface.point[1]: must be a finite number"},
      {"[task]\ndesired_depth = 0", "task.desired_depth: must be > 0, got 0"},
      {"[task]\ninitial_rotation_deg = [0, 0, inf]",
       "task.initial_rotation_deg[2]: must be a finite number"},
      {"[task]\ndesired_position = [nan, 0, 0]", "task.desired_position[0]: must be a finite"},
      {"[controller]\ngain = 0", "controller.gain: must be > 0"},
      {"[controller]\ngain = -1", "controller.gain: must be > 0"},
      {"[controller]\ngain_at_zero = -1", "controller.gain_at_zero: must be >= 0"},
      {"[controller]\ngain = 2\ngain_at_zero = 1", "controller.gain_at_zero: must be >= gain"},
      {"[controller]\ngain_slope_at_zero = -3", "controller.gain_slope_at_zero: must be >= 0"},
      {"[controller]\nmax_linear_speed = -0.1", "controller.max_linear_speed: must be >= 0"},
      {"[controller]\nmax_angular_speed = -1", "controller.max_angular_speed: must be >= 0"},
      {"[controller]\nsingular_threshold = 0", "controller.singular_threshold: must be in (0, 1)"},
      {"[controller]\nsingular_threshold = 1", "controller.singular_threshold: must be in (0, 1)"},
      {"[errors]\nfx_scale = 0", "errors.fx_scale: must be > 0"},
      {"[errors]\nfy_scale = -1", "errors.fy_scale: must be > 0"},
      {"[errors]\nu0_offset = nan", "errors.u0_offset: must be a finite number"},
      {"[errors]\nsensor_rotation_deg = [0, nan, 0]",
       "errors.sensor_rotation_deg[1]: must be a finite number, got nan"},
      {"[simulation]\nt_final = 0", "simulation.t_final: must be > 0"},
      {"[simulation]\nperiod = 0", "simulation.period: must be > 0"},
      {"[simulation]\nt_final = 1\nperiod = 2", "simulation.period: must be <= t_final"},
      {"[simulation]\nrtol = 0", "simulation.rtol: must be in (0, 1)"},
      {"[simulation]\nrtol = 1", "simulation.rtol: must be in (0, 1)"},
      {"[simulation]\natol = 0", "simulation.atol: must be > 0"},
      {"[simulation]\ntolerance = -1e-6", "simulation.tolerance: must be > 0"},
      {"[simulation]\nmax_steps = 0", "simulation.max_steps: must be >= 1"},
      {"[task]\nfeatures = \"object_points\"\ndesired_position = [0, 0, -1]\ndepth = -1\n"
       "[[task.point]]\nposition = [0, 0, 0]\n[[task.point]]\nposition = [1, 0, 0]\n"
       "[[task.point]]\nposition = [0, 1, 0]\n[[task.point]]\nposition = [1, 1, 0]",
       "task.depth: must be > 0, got -1"},
  };
  for (const auto& c : cases) EXPECT_TRUE(parse_fails(c.text, c.prefix)) << c.text;
}

TEST(ScenarioValidation, UnknownKeysTypesAndNames) {
  const BadInput cases[] = {
      {"[controller]\ngian = 0.5", "controller.gian: unknown key"},
      {"[camra]\nfx = 1", "camra: unknown table"},
      {"nmae = \"x\"", "nmae: unknown key"},
      {"[sensor]\nlayout = \"explicit\"\n[[sensor.laser]]\norgin = [0, 0, 0]",
       "sensor.laser[0].orgin: unknown key"},
      {"[surface.extra]\nx = 1", "surface.extra: unknown table"},
      {"[surface]\ntype = \"cone\"", "surface.type: unknown value \"cone\""},
      {"[sensor]\nlayout = \"star\"", "sensor.layout: unknown value \"star\""},
      {"[task]\nfeatures = \"lines\"", "task.features: unknown value \"lines\""},
      {"[task]\ndesired = \"guess\"", "task.desired: unknown value"},
      {"[task]\npoint_coordinates = \"polar\"", "task.point_coordinates: unknown value"},
      {"[task]\ndepth = \"constant\"", "task.depth: unknown value \"constant\""},
      {"[task]\ndepth = true", "task.depth: must be"},
      {"[controller]\ninteraction = \"average\"", "controller.interaction: unknown value"},
      {"[controller]\ndof = \"xyz\"", "controller.dof: unknown value"},
      {"[simulation]\nmode = \"hybrid\"", "simulation.mode: unknown value"},
      {"[camera]\nfx = \"800\"", "camera.fx: must be a number, got string \"800\""},
      {"[camera]\nwidth = 640.0", "camera.width: must be an integer, got float 640"},
      {"[camera]\nwidth = 99999999999", "camera.width: out of range"},
      {"[simulation]\nmax_steps = 1.5", "simulation.max_steps: must be an integer"},
      {"[task]\nfeatures = 3", "task.features: must be a string"},
      {"name = 5", "name: must be a string"},
      {"camera = 5", "camera: must be a table"},
      {"[task]\ninitial_position = [1, 2]",
       "task.initial_position: must be an array of 3 numbers, got an array of 2 elements"},
      {"[task]\ninitial_position = [1, 2, 3, 4]", "task.initial_position: must be an array of 3"},
      {"[task]\ninitial_position = 1.0", "task.initial_position: must be an array of 3"},
      {"[task]\ninitial_position = [1, \"a\", 3]", "task.initial_position[1]: must be a number"},
      {"[surface]\nradii = [1, 2, 3]", "surface.radii: must be an array of 2 numbers"},
      {"[surface]\nQ = [1, 2, 3]", "surface.Q[0]: must be an array of 3 numbers"},
      {"[surface]\nQ = [[1, 0, 0], [0, 1, 0]]", "surface.Q: must be a 3x3 array"},
      {"[sensor]\nlaser = 5", "sensor.laser: must be an array of tables"},
      {"[sensor]\nlaser = [1, 2, 3]", "sensor.laser[0]: must be a table"},
      {"[task]\n[[task.point]]\nposition = [1, 2]", "task.point[0].position: must be an array"},
      {"[task]\n[[task.point]]\n", "task.point[0].position: missing"},
  };
  for (const auto& c : cases) EXPECT_TRUE(parse_fails(c.text, c.prefix)) << c.text;
}

TEST(ScenarioValidation, GeometryAndCounts) {
  const BadInput cases[] = {
      {"[surface]\nnormal = [0, 0, 0]", "surface.normal: must be a non-zero vector"},
      {"[surface]\naxis = [0, 0, 1e-13]", "surface.axis: must be a non-zero vector"},
      {"[surface]\nmajor_direction = [0, 0, 0]", "surface.major_direction: must be a non-zero"},
      {"[sensor]\nlayout = \"explicit\"\n"
       "[[sensor.laser]]\norigin = [0.1, 0, 0]\n"
       "[[sensor.laser]]\norigin = [0, 0.1, 0]\ndirection = [0, 0, 0]\n"
       "[[sensor.laser]]\norigin = [-0.1, 0, 0]",
       "sensor.laser[1].direction: must be a non-zero vector"},
      {"[surface]\ntype = \"elliptic_cylinder\"\naxis = [0, 1, 0]\nmajor_direction = [0, -2, 0]",
       "surface.major_direction: must not be parallel to surface.axis"},
      {"[surface]\ntype = \"hyperbolic_cylinder\"\naxis = [1, 1, 0]\nmajor_direction = [2, 2, 0]",
       "surface.major_direction: must not be parallel"},
      {"[surface]\ntype = \"quadric\"\nQ = [[1, 0.5, 0], [0.4, 1, 0], [0, 0, 1]]",
       "surface.Q: must be symmetric"},
      {"[surface]\nQ = [[1, 0, 0], [0, 1, 0], [0, 0, nan]]", "surface.Q[2][2]: must be a finite"},
      {"[sensor]\nlayout = \"explicit\"\n"
       "[[sensor.laser]]\norigin = [0.1, 0, 0]\n[[sensor.laser]]\norigin = [0, 0.1, 0]",
       "sensor.laser: layout = \"explicit\" needs at least 3 lasers, got 2"},
      {"[sensor]\nlayout = \"explicit\"", "sensor.laser: layout = \"explicit\" needs at least 3"},
      {"[[sensor.laser]]\norigin = [0.1, 0, 0]", "sensor.laser: only allowed with layout"},
      {"[[errors.laser]]\n[[errors.laser]]\n[[errors.laser]]",
       "errors.laser: must have exactly one entry per laser (4), got 3"},
      {"[sensor]\nlayout = \"explicit\"\n"
       "[[sensor.laser]]\norigin = [0.1, 0, 0]\n[[sensor.laser]]\norigin = [0, 0.1, 0]\n"
       "[[sensor.laser]]\norigin = [-0.1, 0, 0]\n"
       "[[errors.laser]]\n[[errors.laser]]\n[[errors.laser]]\n[[errors.laser]]",
       "errors.laser: must have exactly one entry per laser (3), got 4"},
      {"[task]\nfeatures = \"object_points\"\n"
       "[[task.point]]\nposition = [0, 0, 0]\n[[task.point]]\nposition = [1, 0, 0]\n"
       "[[task.point]]\nposition = [0, 1, 0]",
       "task.point: features = \"object_points\" needs at least 4 points, got 3"},
      {"[task]\nfeatures = \"object_points\"", "task.point: features = \"object_points\" needs"},
  };
  for (const auto& c : cases) EXPECT_TRUE(parse_fails(c.text, c.prefix)) << c.text;
}

TEST(ScenarioValidation, AcceptedEdgeValues) {
  // Rotations: any finite value; integers where floats are expected; u0/v0 anywhere;
  // gain_at_zero equal to gain; period equal to t_final; the default cylinder axes.
  const Scenario s = parse_scenario(R"(
[camera]
width = 1
height = 1
u0 = -1000
v0 = 1e6
[task]
initial_rotation_deg = [720, -3600, 1e5]
[controller]
gain = 2
gain_at_zero = 2
[surface]
type = "elliptic_cylinder"
[simulation]
t_final = 1
period = 1
max_steps = 1
)");
  EXPECT_EQ(s.task.initial_rotation_deg, Eigen::Vector3d(720, -3600, 1e5));
  EXPECT_EQ(s.controller.gain_at_zero, 2.0);
  EXPECT_EQ(s.camera.u0, -1000.0);
  // Cross layout with one error entry per laser.
  const Scenario e = parse_scenario(
      "[[errors.laser]]\n[[errors.laser]]\n[[errors.laser]]\n"
      "[[errors.laser]]\nrotation_deg = [1, 0, 0]");
  ASSERT_EQ(e.errors.lasers.size(), 4u);
  EXPECT_EQ(e.errors.lasers[3].rotation_deg, Eigen::Vector3d(1, 0, 0));
  // Symmetric within 1e-12 is accepted (and symmetrised).
  const Scenario q = parse_scenario(
      "[surface]\ntype = \"quadric\"\nQ = [[1, 0.5, 0], [0.5000000000001, 1, 0], [0, 0, 1]]");
  EXPECT_EQ(q.surface.Q(0, 1), q.surface.Q(1, 0));
}

// Found with the round-trip check of the scenario fuzzer (tests/fuzz/regressions/scenario/,
// docs/testing.md): finite elements whose squares or sums overflow were accepted and turned into
// a zero direction or an infinite Q, which the written file then failed to read back.
TEST(ScenarioValidation, HugeFiniteDirectionsAndQuadricsStayFinite) {
  Scenario s = parse_scenario("[surface]\nnormal = [0, 0, 1e200]");
  EXPECT_EQ(s.surface.normal, Eigen::Vector3d(0, 0, 1));
  s = parse_scenario("[surface]\nnormal = [-1e300, 1e300, 0]");
  EXPECT_NEAR(s.surface.normal[0], -std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(s.surface.normal[1], std::sqrt(0.5), 1e-15);
  EXPECT_EQ(s.surface.normal[2], 0.0);
  s = parse_scenario(
      "[sensor]\nlayout = \"explicit\"\n[[sensor.laser]]\ndirection = [1.7e308, 0, 1.7e308]\n"
      "[[sensor.laser]]\n[[sensor.laser]]\n");
  EXPECT_NEAR(s.sensor.lasers[0].direction[0], std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(s.sensor.lasers[0].direction[2], std::sqrt(0.5), 1e-15);
  s = parse_scenario("[surface]\nQ = [[1e308, 1.7e308, 0], [1.7e308, 1, 0], [0, 0, -1.7e308]]");
  EXPECT_EQ(s.surface.Q(0, 0), 1e308);
  EXPECT_EQ(s.surface.Q(0, 1), 1.7e308);
  EXPECT_EQ(s.surface.Q(1, 0), 1.7e308);
  EXPECT_EQ(s.surface.Q(2, 2), -1.7e308);
  // Ordinary values are left bit for bit (subnormal elements too).
  s = parse_scenario("[surface]\nQ = [[5e-324, 0, 0], [0, 1, 0], [0, 0, 1]]");
  EXPECT_EQ(s.surface.Q(0, 0), 5e-324);
  // And the written file reads back to the same scenario.
  const std::string written = scenario_to_toml(s);
  EXPECT_EQ(scenario_to_toml(parse_scenario(written)), written);
}

TEST(ScenarioValidation, BadTomlGivesSourceLineAndColumn) {
  try {
    parse_scenario("name = \"x\"\n[camera\nfx = 1\n", {}, "bad.toml");
    FAIL() << "no throw";
  } catch (const ScenarioError& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.rfind("bad.toml:2:", 0), 0u) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
  EXPECT_TRUE(parse_fails("fx = = 1", "scenario:1:"));
  EXPECT_TRUE(parse_fails("a = 1\na = 2", "scenario:2:"));
}

TEST(ScenarioValidation, FileErrors) {
  const std::filesystem::path missing = kScenarioDir / "does_not_exist.toml";
  EXPECT_TRUE(throws_error([&] { load_scenario_file(missing); },
                           "scenario file '" + missing.string() + "': cannot open ("));
  EXPECT_TRUE(throws_error([&] { load_scenario_file(kScenarioDir); },
                           "scenario file '" + kScenarioDir.string() + "': cannot open"));
  // A bad file names itself in the syntax error.
  const std::filesystem::path bad =
      std::filesystem::temp_directory_path() / "slvs_test_scenario_bad.toml";
  {
    std::ofstream out(bad);
    out << "[task]\ndesired_depth = \n";
  }
  EXPECT_TRUE(throws_error([&] { load_scenario_file(bad); }, bad.string() + ":2:"));
  // Overrides apply to files too.
  EXPECT_EQ(
      load_scenario_file(kScenarioDir / "default.toml", {"controller.gain=4"}).controller.gain,
      4.0);
  std::filesystem::remove(bad);
}

// ---------------------------------------------------------------------------------------------
// Numeric keys

TEST(ScenarioNumber, ReadScalarsAndElements) {
  const Scenario s = rich_scenario();
  EXPECT_EQ(scenario_number(s, "task.desired_depth"), 0.45);
  EXPECT_EQ(scenario_number(s, "camera.width"), 1024.0);
  EXPECT_EQ(scenario_number(s, "camera.fx"), 912.5);
  EXPECT_EQ(scenario_number(s, "simulation.max_steps"), 5000.0);
  EXPECT_EQ(scenario_number(s, "errors.sensor_rotation_deg[1]"), 1.0);
  EXPECT_EQ(scenario_number(s, "errors.u0_offset"), 15.0);
  EXPECT_EQ(scenario_number(s, "surface.radii[1]"), 0.9);
  EXPECT_EQ(scenario_number(s, "surface.Q[0][2]"), 0.3);
  EXPECT_EQ(scenario_number(s, "sensor.laser[2].origin[2]"), 0.02);
  EXPECT_EQ(scenario_number(s, "task.point[1].position[0]"), -1.0);
  EXPECT_EQ(scenario_number(s, "errors.laser[0].rotation_deg[2]"), 0.3);
  EXPECT_EQ(scenario_number(s, "task.desired_position[2]"), -0.5);
  EXPECT_EQ(scenario_number(s, "task.depth"), 0.55);
  EXPECT_EQ(scenario_number(s, "controller.singular_threshold"), 1e-4);
}

TEST(ScenarioNumber, KeyErrors) {
  const Scenario s = parse_scenario(default_scenario_toml());
  auto fails = [&](const std::string& key, const std::string& prefix) {
    return throws_error([&] { scenario_number(s, key); }, prefix);
  };
  EXPECT_TRUE(fails("task.desired_dept", "task.desired_dept: unknown key"));
  EXPECT_TRUE(fails("camra.fx", "camra.fx: unknown key"));
  EXPECT_TRUE(fails("task.features", "task.features: not a numeric key"));
  EXPECT_TRUE(fails("name", "name: not a numeric key"));
  EXPECT_TRUE(fails("camera", "camera: is a table"));
  EXPECT_TRUE(fails("errors.sensor_rotation_deg",
                    "errors.sensor_rotation_deg: is an array of 3 numbers; select an element, "
                    "e.g. errors.sensor_rotation_deg[0]"));
  EXPECT_TRUE(fails("errors.sensor_rotation_deg[3]", "errors.sensor_rotation_deg[3]: index 3"));
  EXPECT_TRUE(fails("camera.fx[0]", "camera.fx[0]: is a number, not an array"));
  EXPECT_TRUE(fails("surface.Q[0]", "surface.Q[0]: is a 3x3 matrix"));
  EXPECT_TRUE(fails("task.desired_position[0]", "task.desired_position[0]: is not set"));
  EXPECT_TRUE(
      fails("sensor.laser[0].origin[0]", "sensor.laser[0].origin[0]: index 0 out of range"));
  EXPECT_TRUE(fails("task.depth", "task.depth: is \"true\", not a number"));
  EXPECT_TRUE(fails("task..depth", "task..depth: invalid key"));
}

TEST(ScenarioNumber, WithNumber) {
  const Scenario s = parse_scenario(default_scenario_toml());
  Scenario t = with_scenario_number(s, "task.desired_depth", 0.8);
  EXPECT_EQ(t.task.desired_depth, 0.8);
  EXPECT_EQ(s.task.desired_depth, 0.6);  // the original is untouched
  EXPECT_EQ(scenario_number(t, "task.desired_depth"), 0.8);

  t = with_scenario_number(s, "errors.sensor_rotation_deg[1]", 3.0);
  EXPECT_EQ(t.errors.sensor_rotation_deg, Eigen::Vector3d(0, 3, 0));
  t = with_scenario_number(t, "errors.sensor_rotation_deg[1]", -1e3);  // any finite angle
  EXPECT_EQ(scenario_number(t, "errors.sensor_rotation_deg[1]"), -1e3);

  t = with_scenario_number(s, "camera.width", 800);
  EXPECT_EQ(t.camera.width, 800);
  t = with_scenario_number(s, "simulation.max_steps", 12);
  EXPECT_EQ(t.simulation.max_steps, 12);

  t = with_scenario_number(s, "task.depth", 0.7);
  EXPECT_EQ(t.task.depth, DepthChoice::kConstant);
  EXPECT_EQ(t.task.depth_value, 0.7);

  // A direction element: the vector is renormalised.
  t = with_scenario_number(s, "surface.normal[0]", 1.0);
  EXPECT_NEAR(t.surface.normal.x(), std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(t.surface.normal.z(), std::sqrt(0.5), 1e-15);

  const Scenario rich = rich_scenario();
  t = with_scenario_number(rich, "sensor.laser[1].origin[0]", 0.2);
  EXPECT_EQ(t.sensor.lasers[1].origin.x(), 0.2);
  t = with_scenario_number(rich, "task.point[0].position[2]", 5.0);
  EXPECT_EQ(t.task.points[0].z(), 5.0);
  t = with_scenario_number(rich, "errors.laser[1].translation[1]", 0.004);
  EXPECT_EQ(t.errors.lasers[1].translation.y(), 0.004);
  t = with_scenario_number(rich, "surface.Q[2][2]", 3.0);
  EXPECT_EQ(t.surface.Q(2, 2), 3.0);
  t = with_scenario_number(rich, "task.desired_rotation_deg[0]", 7.0);
  EXPECT_EQ(t.task.desired_rotation_deg->x(), 7.0);
}

TEST(ScenarioNumber, LinkedKeysTakeOneValue) {
  const Scenario s = parse_scenario(default_scenario_toml());
  const Scenario t = with_scenario_number(s, "errors.fx_scale+errors.fy_scale", 1.2);
  EXPECT_EQ(t.errors.fx_scale, 1.2);
  EXPECT_EQ(t.errors.fy_scale, 1.2);
  EXPECT_EQ(scenario_number(t, "errors.fx_scale+errors.fy_scale"), 1.2);
  const Scenario u = with_scenario_number(s, "errors.fx_scale", 1.1);
  EXPECT_TRUE(throws_error([&] { scenario_number(u, "errors.fx_scale+errors.fy_scale"); },
                           "errors.fx_scale+errors.fy_scale: linked keys differ"));
  EXPECT_TRUE(throws_error([&] { with_scenario_number(s, "errors.fx_scale+errors.nope", 1.0); },
                           "errors.nope: "));
}

TEST(ScenarioNumber, WithNumberRevalidates) {
  const Scenario s = parse_scenario(default_scenario_toml());
  auto fails = [&](const std::string& key, double value, const std::string& prefix) {
    return throws_error([&] { with_scenario_number(s, key, value); }, prefix);
  };
  EXPECT_TRUE(fails("task.desired_depth", -0.5, "task.desired_depth: must be > 0, got -0.5"));
  EXPECT_TRUE(fails("camera.fx", std::nan(""), "camera.fx: must be a finite number, got nan"));
  EXPECT_TRUE(fails("camera.width", 640.5, "camera.width: must be an integer, got 640.5"));
  EXPECT_TRUE(fails("camera.width", 0, "camera.width: must be >= 1"));
  EXPECT_TRUE(fails("simulation.period", 21, "simulation.period: must be <= t_final"));
  EXPECT_TRUE(fails("surface.normal[2]", 0, "surface.normal: must be a non-zero vector"));
  EXPECT_TRUE(fails("controller.singular_threshold", 1, "controller.singular_threshold: "));
  EXPECT_TRUE(fails("task.depth", -1, "task.depth: must be > 0"));
  EXPECT_TRUE(fails("task.features", 1, "task.features: not a numeric key"));
}

}  // namespace
}  // namespace slvs
