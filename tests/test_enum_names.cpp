// One property suite over every closed vocabulary (model/enum_names.hpp): each table names the
// values 0..N-1 in order, every name reads back to its value, names are distinct, and only
// StopReason::kNone (a summary that has not stopped) has the empty name.
#include <gtest/gtest.h>

#include <set>
#include <string>
#include <type_traits>

#include <slvs/analysis/basin.hpp>
#include <slvs/analysis/equilibrium.hpp>
#include <slvs/analysis/layout.hpp>
#include <slvs/analysis/stability.hpp>
#include <slvs/analysis/sweep.hpp>
#include <slvs/coded/pattern_render.hpp>
#include <slvs/coded/triangulate.hpp>
#include <slvs/model/spot.hpp>
#include <slvs/scenario/scenario.hpp>
#include <slvs/servo/simulate.hpp>
#include <slvs/verify/certify.hpp>
#include <slvs/verify/certify_servo.hpp>
#include <slvs/verify/interval_servo.hpp>
#include <slvs/vision/detect.hpp>

namespace slvs {
namespace {

template <class Enum>
class EnumNames : public ::testing::Test {};

using NamedEnums = ::testing::Types<
    SpotStatus, FeatureSetKind, SurfaceType, SensorLayout, DesiredSource, PointCoordinates,
    DepthChoice, InteractionChoice, ControlledDof, SimulationMode, StopReason, PlantKind,
    EquilibriumKind, EquilibriumMethod, StabilityVerdict, StabilityModel, SweepOutcome, BasinClass,
    LayoutObjective, LayoutStartKind, DetectionStatus, BlobRejection, BoxVerdict, EquilibriumProof,
    CounterexampleKind, CertifyVerdict, CandidateKind, ServoParameter, PChoice, PatternKind,
    CodedAxes, ScanCamera, AlbedoMap, EdgeMethod, PixelLight, TriangulationStatus, ProjectorAxis>;
TYPED_TEST_SUITE(EnumNames, NamedEnums);

TYPED_TEST(EnumNames, EveryValueHasOneNameThatReadsBack) {
  using Enum = TypeParam;
  const auto table = names_of(Enum{});
  ASSERT_GE(table.size(), 2u);
  std::set<std::string> seen;
  std::string listed;
  for (std::size_t i = 0; i < table.size(); ++i) {
    const Enum value = static_cast<Enum>(i);
    const std::string name = to_string(value);
    EXPECT_EQ(name, table[i]);
    EXPECT_NE(name, "unknown");
    EXPECT_TRUE(seen.insert(name).second) << "duplicate name '" << name << "'";
    if (name.empty()) {
      EXPECT_TRUE((std::is_same_v<Enum, StopReason> && i == 0));
    }
    EXPECT_EQ(enum_from_string<Enum>(name), value) << name;
    listed += (i ? ", " : "") + name;
  }
  EXPECT_EQ(enum_names<Enum>(), listed);
  EXPECT_FALSE(enum_from_string<Enum>("no such name").has_value());
}

// Names pinned as files and outputs write them: a table out of step with its enum fails here.
// (tests/test_scenario.cpp RichFileValues pins the scenario enums through a file.)
TEST(EnumNames, NamesAreTheWrittenOnes) {
  EXPECT_STREQ(to_string(FeatureSetKind::kObjectPoints), "object_points");
  EXPECT_EQ(enum_from_string<DepthChoice>("true"), DepthChoice::kTrue);
  EXPECT_STREQ(to_string(SpotStatus::kBehindCamera), "behind_camera");
  EXPECT_STREQ(to_string(StopReason::kNone), "");
  EXPECT_STREQ(to_string(StopReason::kDetectionFailed), "detection_failed");
  EXPECT_STREQ(to_string(BoxVerdict::kDecrease), "decrease");
  EXPECT_STREQ(to_string(ServoParameter::kV0Offset), "errors.v0_offset");
  EXPECT_EQ(servo_parameter_from_key("fx_scale"), ServoParameter::kFxScale);
  EXPECT_EQ(servo_parameter_from_key("controller.gain"), ServoParameter::kGain);
  EXPECT_EQ(enum_names<SurfaceType>(),
            "plane, sphere, elliptic_cylinder, hyperbolic_cylinder, quadric");
  EXPECT_FALSE(enum_from_string<SurfaceType>("Plane").has_value());  // case-sensitive
  // The pattern names of [scan] and slvs scan --pattern (docs/coded_light.md).
  EXPECT_EQ(enum_names<PatternKind>(),
            "binary, gray, nary_gray, gray_phase_shift, line_shift, opencv_gray, "
            "debruijn_stripes, marray, grey_ramp, rainbow, pages_debruijn");
  EXPECT_STREQ(to_string(EdgeMethod::kPositiveNegative), "positive_negative");
  EXPECT_STREQ(to_string(PixelLight::kOutsideProjector), "outside_projector");
}

}  // namespace
}  // namespace slvs
