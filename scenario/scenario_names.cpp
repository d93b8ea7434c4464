// Names of the scenario enums, as written in scenario files and outputs, and their reverse
// (model/enum_names.hpp).
#include <slvs/model/enum_names.hpp>
#include <slvs/scenario/scenario.hpp>
#include <slvs/scenario/scenario_toml.hpp>

namespace slvs::inline scenario {
namespace {

// The name table of each enum, found by its type: names_of(Enum{}).
constexpr EnumName<FeatureSetKind> kFeatureSetKindNames[] = {
    {FeatureSetKind::kPlane3d, "plane3d"},
    {FeatureSetKind::kPoints, "points"},
    {FeatureSetKind::kPointsCombination, "points_combination"},
    {FeatureSetKind::kAreaAngles, "area_angles"},
    {FeatureSetKind::kDecoupled, "decoupled"},
    {FeatureSetKind::kRobust, "robust"},
    {FeatureSetKind::kObjectPoints, "object_points"}};
constexpr const auto& names_of(FeatureSetKind) {
  return kFeatureSetKindNames;
}
constexpr EnumName<SurfaceType> kSurfaceTypeNames[] = {
    {SurfaceType::kPlane, "plane"},
    {SurfaceType::kSphere, "sphere"},
    {SurfaceType::kEllipticCylinder, "elliptic_cylinder"},
    {SurfaceType::kHyperbolicCylinder, "hyperbolic_cylinder"},
    {SurfaceType::kQuadric, "quadric"}};
constexpr const auto& names_of(SurfaceType) {
  return kSurfaceTypeNames;
}
constexpr EnumName<SensorLayout> kSensorLayoutNames[] = {{SensorLayout::kCross, "cross"},
                                                         {SensorLayout::kExplicit, "explicit"}};
constexpr const auto& names_of(SensorLayout) {
  return kSensorLayoutNames;
}
constexpr EnumName<DesiredSource> kDesiredSourceNames[] = {{DesiredSource::kTaught, "taught"},
                                                           {DesiredSource::kModel, "model"}};
constexpr const auto& names_of(DesiredSource) {
  return kDesiredSourceNames;
}
constexpr EnumName<PointCoordinates> kPointCoordinatesNames[] = {
    {PointCoordinates::kXY, "xy"}, {PointCoordinates::kEpipolar, "epipolar"}};
constexpr const auto& names_of(PointCoordinates) {
  return kPointCoordinatesNames;
}
constexpr EnumName<DepthChoice> kDepthChoiceNames[] = {{DepthChoice::kTrue, "true"},
                                                       {DepthChoice::kDesired, "desired"},
                                                       {DepthChoice::kConstant, "constant"}};
constexpr const auto& names_of(DepthChoice) {
  return kDepthChoiceNames;
}
constexpr EnumName<InteractionChoice> kInteractionChoiceNames[] = {
    {InteractionChoice::kCurrent, "current"},
    {InteractionChoice::kDesired, "desired"},
    {InteractionChoice::kMean, "mean"}};
constexpr const auto& names_of(InteractionChoice) {
  return kInteractionChoiceNames;
}
constexpr EnumName<ControlledDof> kControlledDofNames[] = {{ControlledDof::kPlane, "plane"},
                                                           {ControlledDof::kAll, "all"}};
constexpr const auto& names_of(ControlledDof) {
  return kControlledDofNames;
}
constexpr EnumName<SimulationMode> kSimulationModeNames[] = {
    {SimulationMode::kContinuous, "continuous"}, {SimulationMode::kDiscrete, "discrete"}};
constexpr const auto& names_of(SimulationMode) {
  return kSimulationModeNames;
}

}  // namespace

const char* to_string(FeatureSetKind value) {
  return name_in(names_of(value), value);
}
const char* to_string(SurfaceType value) {
  return name_in(names_of(value), value);
}
const char* to_string(SensorLayout value) {
  return name_in(names_of(value), value);
}
const char* to_string(DesiredSource value) {
  return name_in(names_of(value), value);
}
const char* to_string(PointCoordinates value) {
  return name_in(names_of(value), value);
}
const char* to_string(DepthChoice value) {
  return name_in(names_of(value), value);
}
const char* to_string(InteractionChoice value) {
  return name_in(names_of(value), value);
}
const char* to_string(ControlledDof value) {
  return name_in(names_of(value), value);
}
const char* to_string(SimulationMode value) {
  return name_in(names_of(value), value);
}

template <class Enum>
std::optional<Enum> enum_from_string(std::string_view name) {
  return value_named(names_of(Enum{}), name);
}

template <class Enum>
std::string enum_names() {
  return names_in(names_of(Enum{}));
}

#define SLVS_INSTANTIATE_ENUM_NAMES(Enum)                                \
  template std::optional<Enum> enum_from_string<Enum>(std::string_view); \
  template std::string enum_names<Enum>();

SLVS_INSTANTIATE_ENUM_NAMES(FeatureSetKind)
SLVS_INSTANTIATE_ENUM_NAMES(SurfaceType)
SLVS_INSTANTIATE_ENUM_NAMES(SensorLayout)
SLVS_INSTANTIATE_ENUM_NAMES(DesiredSource)
SLVS_INSTANTIATE_ENUM_NAMES(PointCoordinates)
SLVS_INSTANTIATE_ENUM_NAMES(DepthChoice)
SLVS_INSTANTIATE_ENUM_NAMES(InteractionChoice)
SLVS_INSTANTIATE_ENUM_NAMES(ControlledDof)
SLVS_INSTANTIATE_ENUM_NAMES(SimulationMode)

#undef SLVS_INSTANTIATE_ENUM_NAMES

}  // namespace slvs::inline scenario
