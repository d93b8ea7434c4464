// Names of the scenario enums, as written in scenario files and outputs, and their reverse.
#include <slvs/scenario/scenario.hpp>
#include <slvs/scenario/scenario_toml.hpp>

#include <array>
#include <utility>

namespace slvs::inline scenario {
namespace {

template <class Enum>
struct EnumNames;  // static constexpr std::array<std::pair<Enum, const char*>, N> kNames

template <>
struct EnumNames<FeatureSetKind> {
  static constexpr std::array<std::pair<FeatureSetKind, const char*>, 7> kNames{{
      {FeatureSetKind::kPlane3d, "plane3d"},
      {FeatureSetKind::kPoints, "points"},
      {FeatureSetKind::kPointsCombination, "points_combination"},
      {FeatureSetKind::kAreaAngles, "area_angles"},
      {FeatureSetKind::kDecoupled, "decoupled"},
      {FeatureSetKind::kRobust, "robust"},
      {FeatureSetKind::kObjectPoints, "object_points"},
  }};
};

template <>
struct EnumNames<SurfaceType> {
  static constexpr std::array<std::pair<SurfaceType, const char*>, 5> kNames{{
      {SurfaceType::kPlane, "plane"},
      {SurfaceType::kSphere, "sphere"},
      {SurfaceType::kEllipticCylinder, "elliptic_cylinder"},
      {SurfaceType::kHyperbolicCylinder, "hyperbolic_cylinder"},
      {SurfaceType::kQuadric, "quadric"},
  }};
};

template <>
struct EnumNames<SensorLayout> {
  static constexpr std::array<std::pair<SensorLayout, const char*>, 2> kNames{{
      {SensorLayout::kCross, "cross"},
      {SensorLayout::kExplicit, "explicit"},
  }};
};

template <>
struct EnumNames<DesiredSource> {
  static constexpr std::array<std::pair<DesiredSource, const char*>, 2> kNames{{
      {DesiredSource::kTaught, "taught"},
      {DesiredSource::kModel, "model"},
  }};
};

template <>
struct EnumNames<PointCoordinates> {
  static constexpr std::array<std::pair<PointCoordinates, const char*>, 2> kNames{{
      {PointCoordinates::kXY, "xy"},
      {PointCoordinates::kEpipolar, "epipolar"},
  }};
};

template <>
struct EnumNames<DepthChoice> {
  static constexpr std::array<std::pair<DepthChoice, const char*>, 3> kNames{{
      {DepthChoice::kTrue, "true"},
      {DepthChoice::kDesired, "desired"},
      {DepthChoice::kConstant, "constant"},
  }};
};

template <>
struct EnumNames<InteractionChoice> {
  static constexpr std::array<std::pair<InteractionChoice, const char*>, 3> kNames{{
      {InteractionChoice::kCurrent, "current"},
      {InteractionChoice::kDesired, "desired"},
      {InteractionChoice::kMean, "mean"},
  }};
};

template <>
struct EnumNames<ControlledDof> {
  static constexpr std::array<std::pair<ControlledDof, const char*>, 2> kNames{{
      {ControlledDof::kPlane, "plane"},
      {ControlledDof::kAll, "all"},
  }};
};

template <>
struct EnumNames<SimulationMode> {
  static constexpr std::array<std::pair<SimulationMode, const char*>, 2> kNames{{
      {SimulationMode::kContinuous, "continuous"},
      {SimulationMode::kDiscrete, "discrete"},
  }};
};

template <class Enum>
const char* name_of(Enum value) {
  for (const auto& [e, name] : EnumNames<Enum>::kNames) {
    if (e == value) return name;
  }
  return "unknown";
}

}  // namespace

const char* to_string(FeatureSetKind kind) {
  return name_of(kind);
}
const char* to_string(SurfaceType type) {
  return name_of(type);
}
const char* to_string(SensorLayout layout) {
  return name_of(layout);
}
const char* to_string(DesiredSource source) {
  return name_of(source);
}
const char* to_string(PointCoordinates coordinates) {
  return name_of(coordinates);
}
const char* to_string(DepthChoice depth) {
  return name_of(depth);
}
const char* to_string(InteractionChoice interaction) {
  return name_of(interaction);
}
const char* to_string(ControlledDof dof) {
  return name_of(dof);
}
const char* to_string(SimulationMode mode) {
  return name_of(mode);
}

template <class Enum>
std::optional<Enum> enum_from_string(std::string_view name) {
  for (const auto& [e, n] : EnumNames<Enum>::kNames) {
    if (name == n) return e;
  }
  return std::nullopt;
}

template <class Enum>
std::string enum_names() {
  std::string out;
  for (const auto& [e, n] : EnumNames<Enum>::kNames) {
    if (!out.empty()) out += ", ";
    out += n;
  }
  return out;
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
