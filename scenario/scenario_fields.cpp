// The scenario schema (scenario_fields.hpp): every key of a scenario file, once.
#include <slvs/scenario/scenario_fields.hpp>

#include <type_traits>

#include <slvs/scenario/scenario_toml.hpp>

namespace slvs::inline scenario {
namespace {

template <class>
struct MemberTraits;
template <class Owner, class T>
struct MemberTraits<T Owner::*> {
  using owner = Owner;
  using type = T;
};

template <class E>
EnumRef enum_ref(E* value) {
  EnumRef r;
  r.value = value;
  r.name = [](const void* v) { return to_string(*static_cast<const E*>(v)); };
  r.assign = [](void* v, std::string_view name) {
    const std::optional<E> e = enum_from_string<E>(name);
    if (e) *static_cast<E*>(v) = *e;
    return e.has_value();
  };
  r.names = [] { return enum_names<E>(); };
  return r;
}

template <class T>
FieldRef ref_to(T* field) {
  if constexpr (std::is_enum_v<T>)
    return enum_ref(field);
  else
    return FieldRef(field);
}

template <class T>
constexpr int length_of() {
  if constexpr (std::is_same_v<T, Eigen::Vector2d>) return 2;
  if constexpr (std::is_same_v<T, Eigen::Vector3d> || std::is_same_v<T, Eigen::Matrix3d> ||
                std::is_same_v<T, std::optional<Eigen::Vector3d>>)
    return 3;
  return 0;
}

template <class T>
constexpr FieldType type_of() {
  if constexpr (std::is_enum_v<T>) return FieldType::kEnum;
  if constexpr (std::is_same_v<T, std::string>) return FieldType::kString;
  if constexpr (std::is_same_v<T, int> || std::is_same_v<T, long>) return FieldType::kInteger;
  if constexpr (std::is_same_v<T, bool>) return FieldType::kBoolean;
  if constexpr (std::is_same_v<T, double>) return FieldType::kNumber;
  if constexpr (std::is_same_v<T, Eigen::Vector2d> || std::is_same_v<T, Eigen::Vector3d>)
    return FieldType::kVector;
  if constexpr (std::is_same_v<T, Eigen::Matrix3d>) return FieldType::kMatrix;
  if constexpr (std::is_same_v<T, std::optional<Eigen::Vector3d>>)
    return FieldType::kOptionalVector;
}

// A field that is a member of its owner struct.
template <auto Member>
FieldSpec field(std::string_view name, FieldRule rule, std::string_view unit, std::string_view doc,
                std::string_view used_by = "") {
  using Traits = MemberTraits<decltype(Member)>;
  FieldSpec f;
  f.name = name;
  f.type = type_of<typename Traits::type>();
  f.length = length_of<typename Traits::type>();
  f.rule = rule;
  f.unit = unit;
  f.used_by = used_by;
  f.doc = doc;
  f.ref = [](void* owner) {
    return ref_to(&(static_cast<typename Traits::owner*>(owner)->*Member));
  };
  return f;
}

// A field of a struct member of the section (Outer: section -> struct, Inner: struct -> field),
// read and written as a key of the section itself.
template <auto Outer, auto Inner>
FieldSpec nested_field(std::string_view name, FieldRule rule, std::string_view unit,
                       std::string_view doc, std::string_view used_by = "") {
  using OuterTraits = MemberTraits<decltype(Outer)>;
  using InnerTraits = MemberTraits<decltype(Inner)>;
  FieldSpec f = field<Inner>(name, rule, unit, doc, used_by);
  f.ref = [](void* owner) {
    auto& inner = static_cast<typename OuterTraits::owner*>(owner)->*Outer;
    return ref_to(&(inner.*Inner));
  };
  static_assert(std::is_same_v<typename OuterTraits::type, typename InnerTraits::owner>);
  return f;
}

// An array of tables: a std::vector member whose elements are the entries.
template <auto Member>
FieldSpec tables(std::string_view name, const TableSpec* entry, std::string_view doc) {
  using Traits = MemberTraits<decltype(Member)>;
  using Owner = typename Traits::owner;
  FieldSpec f;
  f.name = name;
  f.type = FieldType::kTables;
  f.doc = doc;
  f.entry = entry;
  f.tables.size = [](void* o) { return (static_cast<Owner*>(o)->*Member).size(); };
  f.tables.at = [](void* o, std::size_t i) -> void* {
    return &(static_cast<Owner*>(o)->*Member)[i];
  };
  f.tables.append = [](void* o) -> void* {
    return &(static_cast<Owner*>(o)->*Member).emplace_back();
  };
  return f;
}

template <auto Section>
void* section_of(Scenario& s) {
  return &(s.*Section);
}

const TableSpec kSensorLaser{
    "sensor.laser",
    "`[[sensor.laser]]` entries (ray `origin + mu * direction`, `mu > 0`):",
    nullptr,
    {field<&LaserConfig::origin>("origin", FieldRule::kFinite, "m", "Ray origin, camera frame"),
     field<&LaserConfig::direction>("direction", FieldRule::kDirection, "",
                                    "Ray direction, non-zero, normalised on load")}};

// A task point is the entry itself (an Eigen::Vector3d).
FieldSpec point_position() {
  FieldSpec f;
  f.name = "position";
  f.type = FieldType::kVector;
  f.length = 3;
  f.rule = FieldRule::kFinite;
  f.unit = "m";
  f.doc = "Point in the world frame";
  f.ref = [](void* owner) { return FieldRef(static_cast<Eigen::Vector3d*>(owner)); };
  f.required = true;
  return f;
}
const TableSpec kTaskPoint{"task.point", "`[[task.point]]` entries:", nullptr, {point_position()}};

const TableSpec kErrorsLaser{
    "errors.laser",
    "`[[errors.laser]]` entries (a rigid error about the laser's own origin, after the sensor\n"
    "misalignment):",
    nullptr,
    {field<&LaserErrorConfig::rotation_deg>("rotation_deg", FieldRule::kFinite, "deg",
                                            "Rotation (rotation vector)"),
     field<&LaserErrorConfig::translation>("translation", FieldRule::kFinite, "m", "Translation")}};

FieldSpec task_depth() {
  FieldSpec f;
  f.name = "depth";
  f.type = FieldType::kDepth;
  f.rule = FieldRule::kPositive;
  f.unit = "m";
  f.doc =
      "`object_points`: depth used in `L_hat`: `\"true\"`, `\"desired\"`, or a number > 0 (a "
      "constant depth; `DepthChoice::kConstant`, `depth_value`)";
  f.ref = [](void* owner) {
    auto* task = static_cast<TaskConfig*>(owner);
    return FieldRef(DepthRef{&task->depth, &task->depth_value});
  };
  return f;
}

std::vector<TableSpec> make_schema() {
  using R = FieldRule;
  std::vector<TableSpec> t;
  t.push_back({"",
               "Top level",
               [](Scenario& s) -> void* { return &s; },
               {field<&Scenario::name>("name", R::kNone, "", "Study name, used in outputs")}});
  t.push_back(
      {"camera",
       "`[camera]`: nominal pinhole camera",
       &section_of<&Scenario::camera>,
       {field<&CameraConfig::width>("width", R::kAtLeastOne, "px", "Image width, >= 1"),
        field<&CameraConfig::height>("height", R::kAtLeastOne, "px", "Image height, >= 1"),
        field<&CameraConfig::fx>("fx", R::kPositive, "px", "Focal length along u, > 0"),
        field<&CameraConfig::fy>("fy", R::kPositive, "px", "Focal length along v, > 0"),
        field<&CameraConfig::u0>("u0", R::kFinite, "px", "Principal point u (any finite value)"),
        field<&CameraConfig::v0>("v0", R::kFinite, "px", "Principal point v (any finite value)"),
        field<&CameraConfig::k1>("k1", R::kFinite, "", "Radial distortion, coefficient of r^2"),
        field<&CameraConfig::k2>("k2", R::kFinite, "", "Radial distortion, coefficient of r^4")},
       "Pixels `u = u0 + fx * x_d`, `v = v0 + fy * y_d`, with `x_d = x (1 + k1 r^2 + k2 r^4)`,\n"
       "`r^2 = x^2 + y^2`, `(x, y)` the normalised image point."});
  t.push_back(
      {"sensor",
       "`[sensor]`: nominal structured-light sensor (camera frame)",
       &section_of<&Scenario::sensor>,
       {field<&SensorConfig::layout>(
            "layout", R::kNone, "",
            "`\"cross\"`: four lasers parallel to the optical axis through `(L,0,0)`, "
            "`(0,L,0)`, `(-L,0,0)`, `(0,-L,0)`; `\"explicit\"`: the `[[sensor.laser]]` list"),
        field<&SensorConfig::half_width>(
            "half_width", R::kPositive, "m",
            "`L`, distance of the cross lasers from the optical axis, > 0"),
        tables<&SensorConfig::lasers>(
            "laser", &kSensorLaser,
            "Explicit layout only (an error with `\"cross\"`): at least 3 entries")}});
  t.push_back(
      {"surface",
       "`[surface]`: observed surface (world frame)",
       &section_of<&Scenario::surface>,
       {field<&SurfaceConfig::type>("type", R::kNone, "",
                                    "`\"plane\"`, `\"sphere\"`, `\"elliptic_cylinder\"`, "
                                    "`\"hyperbolic_cylinder\"`, `\"quadric\"`"),
        field<&SurfaceConfig::normal>(
            "normal", R::kDirection, "",
            "Normal, non-zero, normalised; plane `normal . (P - point) = 0`", "plane"),
        field<&SurfaceConfig::point>("point", R::kFinite, "m", "A point of the plane", "plane"),
        field<&SurfaceConfig::center>("center", R::kFinite, "m",
                                      "Center (cylinders: origin of the local frame)",
                                      "sphere, cylinders"),
        field<&SurfaceConfig::radius>("radius", R::kPositive, "m",
                                      "`\\|P - center\\| = radius`, > 0", "sphere"),
        field<&SurfaceConfig::axis>("axis", R::kDirection, "",
                                    "Cylinder axis (local z), non-zero, normalised", "cylinders"),
        field<&SurfaceConfig::major_direction>(
            "major_direction", R::kDirection, "",
            "Local x (direction of radius a), non-zero, normalised, not parallel to `axis` "
            "(checked for cylinders: `\\|axis x major_direction\\| > 1e-9`)",
            "cylinders"),
        field<&SurfaceConfig::radii>("radii", R::kPositive, "m",
                                     "`(a, b)`, each > 0; elliptic `(x/a)^2 + (y/b)^2 = 1`, "
                                     "hyperbolic `(x/a)^2 - (y/b)^2 = 1`",
                                     "cylinders"),
        field<&SurfaceConfig::Q>("Q", R::kSymmetric, "",
                                 "`P' Q P + 2 q' P + q0 = 0`; symmetric within 1e-12 (then "
                                 "symmetrised); rows are `Q[0]`, `Q[1]`, `Q[2]`",
                                 "quadric"),
        field<&SurfaceConfig::q>("q", R::kFinite, "", "Linear term", "quadric"),
        field<&SurfaceConfig::q0>("q0", R::kFinite, "", "Constant term", "quadric")},
       "All keys are accepted (and validated) whatever the type; each type uses its own."});
  t.push_back(
      {"task",
       "`[task]`: servoing task",
       &section_of<&Scenario::task>,
       {field<&TaskConfig::features>(
            "features", R::kNone, "",
            "Feature set: `\"plane3d\"`, `\"points\"`, `\"points_combination\"`, "
            "`\"area_angles\"`, `\"decoupled\"`, `\"robust\"`, `\"object_points\"`"),
        field<&TaskConfig::desired_depth>(
            "desired_depth", R::kPositive, "m",
            "Depth of the surface along the optical axis at the desired pose, > 0"),
        field<&TaskConfig::desired>("desired", R::kNone, "",
                                    "`s*`: `\"taught\"` (measured by the true system at the "
                                    "desired pose) or `\"model\"` (computed from the nominal "
                                    "model)"),
        field<&TaskConfig::initial_position>("initial_position", R::kFinite, "m",
                                             "Initial camera position in the world"),
        field<&TaskConfig::initial_rotation_deg>("initial_rotation_deg", R::kFinite, "deg",
                                                 "Initial camera orientation (rotation vector)"),
        field<&TaskConfig::point_coordinates>(
            "point_coordinates", R::kNone, "",
            "`points` set: `\"xy\"` (both image coordinates of every spot, 2N) or "
            "`\"epipolar\"` (the coordinate along each nominal epipolar line, N)"),
        field<&TaskConfig::desired_position>(
            "desired_position", R::kFinite, "m",
            "Desired camera position. Laser tasks: if unset, the camera faces the surface along "
            "its normal at `desired_depth`, where the initial optical axis meets it"),
        field<&TaskConfig::desired_rotation_deg>(
            "desired_rotation_deg", R::kFinite, "deg",
            "Desired camera orientation (rotation vector), same rule"),
        task_depth(),
        tables<&TaskConfig::points>(
            "point", &kTaskPoint,
            "`object_points`: the world points, at least 4 with that feature set")}});
  t.push_back(
      {"controller",
       "`[controller]`: control law `v = -lambda L_hat^+ (s - s*)`",
       &section_of<&Scenario::controller>,
       {field<&ControllerConfig::gain>("gain", R::kPositive, "1/s",
                                       "`lambda` (gain at infinity when adaptive), > 0"),
        field<&ControllerConfig::interaction>("interaction", R::kNone, "",
                                              "`L_hat` at the `\"current\"` pose, the "
                                              "`\"desired\"` pose, or the `\"mean\"` of both"),
        field<&ControllerConfig::dof>("dof", R::kNone, "",
                                      "`\"plane\"`: `(Vz, Wx, Wy)`; `\"all\"`: `(V, W)`"),
        field<&ControllerConfig::gain_at_zero>(
            "gain_at_zero", R::kNonNegative, "1/s",
            "Adaptive gain at `\\|e\\| = 0`; 0 = constant gain; >= 0, and >= `gain` when > 0"),
        field<&ControllerConfig::gain_slope_at_zero>(
            "gain_slope_at_zero", R::kNonNegative, "",
            "Slope of the adaptive gain at `\\|e\\| = 0`, >= 0"),
        field<&ControllerConfig::max_linear_speed>("max_linear_speed", R::kNonNegative, "m/s",
                                                   "Saturation of `\\|V\\|`, >= 0 (0 = no limit)"),
        field<&ControllerConfig::max_angular_speed>("max_angular_speed", R::kNonNegative, "rad/s",
                                                    "Saturation of `\\|W\\|`, >= 0 (0 = no limit)"),
        field<&ControllerConfig::singular_threshold>(
            "singular_threshold", R::kOpenUnit, "",
            "`L_hat` singular when its r-th singular value over the first drops below this (r "
            "= rank at the desired pose); in (0, 1)")},
       "Adaptive gain when `gain_at_zero > 0`:\n"
       "`lambda(|e|) = (l0 - linf) exp(-slope |e| / (l0 - linf)) + linf`, `l0 = gain_at_zero`,\n"
       "`linf = gain`, `slope = gain_slope_at_zero`. Saturation scales the whole screw."});
  t.push_back(
      {"errors",
       "`[errors]`: truth minus belief",
       &section_of<&Scenario::errors>,
       {field<&ErrorsConfig::sensor_rotation_deg>("sensor_rotation_deg", R::kFinite, "deg",
                                                  "Sensor misalignment rotation (rotation vector)"),
        field<&ErrorsConfig::sensor_translation>("sensor_translation", R::kFinite, "m",
                                                 "Sensor misalignment translation"),
        field<&ErrorsConfig::fx_scale>("fx_scale", R::kPositive, "", "True / nominal fx, > 0"),
        field<&ErrorsConfig::fy_scale>("fy_scale", R::kPositive, "", "True / nominal fy, > 0"),
        field<&ErrorsConfig::u0_offset>("u0_offset", R::kFinite, "px", "True u0 - nominal u0"),
        field<&ErrorsConfig::v0_offset>("v0_offset", R::kFinite, "px", "True v0 - nominal v0"),
        field<&ErrorsConfig::hand_eye_rotation_deg>(
            "hand_eye_rotation_deg", R::kFinite, "deg",
            "Hand-eye rotation error `R_he` (rotation vector)"),
        field<&ErrorsConfig::projector_fx_scale>("projector_fx_scale", R::kPositive, "",
                                                 "True / nominal projector fx, > 0"),
        field<&ErrorsConfig::projector_fy_scale>("projector_fy_scale", R::kPositive, "",
                                                 "True / nominal projector fy, > 0"),
        field<&ErrorsConfig::projector_u0_offset>("projector_u0_offset", R::kFinite, "px",
                                                  "True projector u0 - nominal u0"),
        field<&ErrorsConfig::projector_v0_offset>("projector_v0_offset", R::kFinite, "px",
                                                  "True projector v0 - nominal v0"),
        field<&ErrorsConfig::projector_rotation_deg>(
            "projector_rotation_deg", R::kFinite, "deg",
            "Projector mounting error: rotation (rotation vector, camera frame, about the "
            "projector centre)"),
        field<&ErrorsConfig::projector_translation>("projector_translation", R::kFinite, "m",
                                                    "Projector mounting error: translation, "
                                                    "camera frame"),
        tables<&ErrorsConfig::lasers>(
            "laser", &kErrorsLaser,
            "Per-laser errors: none, or exactly one entry per laser (4 for the cross, else the "
            "number of `[[sensor.laser]]`)")},
       "True laser k = `(R_m O_k + t_m, R_m u_k)`, `R_m` from `sensor_rotation_deg`, `t_m` =\n"
       "`sensor_translation`; true `fx = fx_scale * fx`, true `u0 = u0 + u0_offset` (same for y);\n"
       "the robot applies the commanded screw `(V, W)` as `(R_he V, R_he W)` in the camera."});
  t.push_back(
      {"simulation",
       "`[simulation]`",
       &section_of<&Scenario::simulation>,
       {field<&SimulationConfig::mode>("mode", R::kNone, "",
                                       "`\"continuous\"` (CVODE integration) or `\"discrete\"` "
                                       "(one command per period)"),
        field<&SimulationConfig::t_final>("t_final", R::kPositive, "s", "Simulated time, > 0"),
        field<&SimulationConfig::period>(
            "period", R::kPositive, "s",
            "Control period (discrete) and output sampling (continuous); > 0 and <= `t_final`"),
        field<&SimulationConfig::rtol>("rtol", R::kOpenUnit, "",
                                       "CVODE relative tolerance, in (0, 1)"),
        field<&SimulationConfig::atol>("atol", R::kPositive, "", "CVODE absolute tolerance, > 0"),
        field<&SimulationConfig::tolerance>("tolerance", R::kPositive, "",
                                            "Converged when `\\|s - s*\\| < tolerance`, > 0"),
        field<&SimulationConfig::max_steps>("max_steps", R::kAtLeastOne, "",
                                            "CVODE internal steps / discrete periods, >= 1"),
        field<&SimulationConfig::max_step>(
            "max_step", R::kNonNegative, "s",
            "Largest CVODE step (continuous mode), >= 0; 0 = no limit (CVODE's own choice)")}});
  t.push_back(
      {"projector",
       "`[projector]`: nominal projector of coded structured light (`slvs scan`)",
       &section_of<&Scenario::projector>,
       {field<&ProjectorConfig::width>("width", R::kAtLeastOne, "px", "Projector columns, >= 2"),
        field<&ProjectorConfig::height>("height", R::kAtLeastOne, "px", "Projector rows, >= 2"),
        field<&ProjectorConfig::fx>("fx", R::kPositive, "px", "Focal length along u_p, > 0"),
        field<&ProjectorConfig::fy>("fy", R::kPositive, "px", "Focal length along v_p, > 0"),
        field<&ProjectorConfig::u0>("u0", R::kFinite, "px", "Principal point u_p"),
        field<&ProjectorConfig::v0>("v0", R::kFinite, "px", "Principal point v_p"),
        field<&ProjectorConfig::k1>("k1", R::kFinite, "", "Radial distortion, coefficient of r^2"),
        field<&ProjectorConfig::k2>("k2", R::kFinite, "", "Radial distortion, coefficient of r^4"),
        field<&ProjectorConfig::position>("position", R::kFinite, "m",
                                          "Projector centre in the camera frame"),
        field<&ProjectorConfig::rotation_deg>(
            "rotation_deg", R::kFinite, "deg",
            "Camera-from-projector rotation (rotation vector): `X_c = R X_p + position`")},
       "An inverse pinhole with the camera's pixel convention (pixel `(i, j)` covers `[i, i + 1) "
       "x [j, j + 1)`),\nrigidly mounted on the camera. Every scenario has one (these defaults "
       "when the table is absent);\nonly `slvs scan` uses it."});
  t.push_back(
      {"scan",
       "`[scan]`: coded structured-light scan (`slvs scan`)",
       &section_of<&Scenario::scan>,
       {field<&ScanConfig::pattern>(
            "pattern", R::kNone, "",
            "`\"binary\"`, `\"gray\"`, `\"nary_gray\"`, `\"gray_phase_shift\"`, "
            "`\"line_shift\"`, `\"opencv_gray\"`, `\"debruijn_stripes\"`, `\"marray\"`, "
            "`\"grey_ramp\"`, `\"rainbow\"`, `\"pages_debruijn\"`"),
        field<&ScanConfig::axes>("axes", R::kNone, "",
                                 "Time-multiplexed codes: `\"columns\"`, `\"rows\"` or "
                                 "`\"both\"` (ray triangulation)"),
        field<&ScanConfig::camera>("camera", R::kNone, "",
                                   "`\"colour\"` (BGR frames) or `\"grey\"` camera"),
        field<&ScanConfig::supersampling>("supersampling", R::kAtLeastOne, "",
                                          "n x n rays per camera pixel, 1..8"),
        field<&ScanConfig::crosstalk>("crosstalk", R::kNonNegative, "",
                                      "`A`: camera channel i from projector channel j, rows "
                                      "R, G, B; elements >= 0"),
        field<&ScanConfig::reflectance>("reflectance", R::kNonNegative, "",
                                        "`K`: surface reflectance per channel (R, G, B), >= 0"),
        field<&ScanConfig::albedo>("albedo", R::kNone, "",
                                   "`\"uniform\"` (`reflectance`) or `\"checker\"` "
                                   "(squares of `reflectance` and `checker_reflectance`)"),
        field<&ScanConfig::checker_reflectance>("checker_reflectance", R::kNonNegative, "",
                                                "Second reflectance of the checker, >= 0"),
        field<&ScanConfig::checker_size>("checker_size", R::kPositive, "m",
                                         "Checker square side (world x, y), > 0"),
        field<&ScanConfig::gamma>("gamma", R::kPositive, "",
                                  "`P`: projector response `gain (c / 255)^gamma` per channel, "
                                  "> 0"),
        field<&ScanConfig::projector_gain>("projector_gain", R::kPositive, "grey",
                                           "Grey levels of a white pixel on `K = 1` at normal "
                                           "incidence, > 0"),
        field<&ScanConfig::ambient>("ambient", R::kNonNegative, "grey",
                                    "`C0`: ambient camera reading per channel, >= 0"),
        field<&ScanConfig::projector_blur>("projector_blur", R::kNonNegative, "px",
                                           "Projector defocus (Gaussian sigma, projector "
                                           "pixels), >= 0"),
        field<&ScanConfig::camera_blur>("camera_blur", R::kNonNegative, "px",
                                        "Camera PSF (Gaussian sigma, camera pixels), >= 0"),
        field<&ScanConfig::read_noise>("read_noise", R::kNonNegative, "grey",
                                       "Read noise standard deviation, >= 0"),
        field<&ScanConfig::electrons_per_grey>(
            "electrons_per_grey", R::kNonNegative, "",
            "Shot noise: variance grey / this (0 = no shot noise), >= 0"),
        field<&ScanConfig::seed>("seed", R::kNone, "",
                                 "Noise seed (frame f of seed s: its own "
                                 "stream)"),
        field<&ScanConfig::max_depth_per_pixel>(
            "max_depth_per_pixel", R::kPositive, "m/px",
            "Single-axis triangulation: a point whose first-order depth error per projector "
            "pixel exceeds this is refused (the camera ray grazes the projector's plane, e.g. "
            "rows coded with a horizontal baseline), > 0"),
        // Time-multiplexed patterns (coded/time_code.hpp).
        nested_field<&ScanConfig::time, &TimeCodeOptions::bits>(
            "bits", R::kNone, "",
            "Bits per coded axis, 0 = full resolution; b > 0: stripes of 2^(full - b) projector "
            "pixels",
            "binary, gray"),
        nested_field<&ScanConfig::time, &TimeCodeOptions::inverse>(
            "inverse", R::kNone, "", "Each code frame followed by its inverse (robust bits)",
            "binary, gray, gray_phase_shift, line_shift"),
        nested_field<&ScanConfig::time, &TimeCodeOptions::edges>(
            "edges", R::kNone, "",
            "Sub-pixel stripe edges (Trobina): `\"none\"`, `\"positive_negative\"` (needs "
            "`inverse`), `\"threshold\"`",
            "binary, gray"),
        nested_field<&ScanConfig::time, &TimeCodeOptions::min_contrast>(
            "min_contrast", R::kNone, "grey", "White - black below this: shadow, not decoded",
            "time-multiplexed"),
        nested_field<&ScanConfig::time, &TimeCodeOptions::min_margin>(
            "min_margin", R::kNone, "",
            "A bit closer to its threshold than this fraction of half the contrast: refused, in "
            "[0, 1)",
            "time-multiplexed"),
        nested_field<&ScanConfig::time, &TimeCodeOptions::levels>(
            "levels", R::kNone, "", "Levels per colour channel (levels^3 colours), >= 2",
            "nary_gray"),
        nested_field<&ScanConfig::time, &TimeCodeOptions::period>(
            "period", R::kNone, "px", "Phase period / line spacing, projector pixels, even, >= 4",
            "gray_phase_shift, line_shift"),
        nested_field<&ScanConfig::time, &TimeCodeOptions::phase_steps>(
            "phase_steps", R::kNone, "", "Phase steps N, >= 3", "gray_phase_shift"),
        nested_field<&ScanConfig::time, &TimeCodeOptions::min_modulation>(
            "min_modulation", R::kNone, "", "Modulation B / A below this: refused, in (0, 1]",
            "gray_phase_shift"),
        nested_field<&ScanConfig::time, &TimeCodeOptions::line_step>(
            "line_step", R::kNone, "px", "Line width and shift per frame, divides `period`",
            "line_shift"),
        nested_field<&ScanConfig::time, &TimeCodeOptions::opencv_black_threshold>(
            "opencv_black_threshold", R::kNone, "grey",
            "Shadow mask: `\\|white - black\\|` must exceed it (OpenCV's default 40)",
            "opencv_gray"),
        nested_field<&ScanConfig::time, &TimeCodeOptions::opencv_white_threshold>(
            "opencv_white_threshold", R::kNone, "grey",
            "A bit is invalid when `\\|pattern - inverse\\|` is below it (OpenCV's default 5)",
            "opencv_gray"),
        // One-shot patterns and direct codes (coded/one_shot.hpp).
        nested_field<&ScanConfig::one_shot, &OneShotOptions::stripe_width>(
            "stripe_width", R::kNone, "px",
            "Stripe width, projector pixels, >= 2; 0 = the widest that fits the whole sequence",
            "debruijn_stripes, pages_debruijn"),
        nested_field<&ScanConfig::one_shot, &OneShotOptions::debruijn_symbols>(
            "debruijn_symbols", R::kNone, "", "Transition symbols k, 2..5", "debruijn_stripes"),
        nested_field<&ScanConfig::one_shot, &OneShotOptions::debruijn_order>(
            "debruijn_order", R::kNone, "", "Window order n, 2..6, k^n <= 4096",
            "debruijn_stripes"),
        nested_field<&ScanConfig::one_shot, &OneShotOptions::pages_hues>(
            "pages_hues", R::kNone, "", "Stripe hues, 3..6", "pages_debruijn"),
        nested_field<&ScanConfig::one_shot, &OneShotOptions::pages_order>(
            "pages_order", R::kNone, "", "Order of the De Bruijn sequence of hue steps",
            "pages_debruijn"),
        nested_field<&ScanConfig::one_shot, &OneShotOptions::pages_border_level>(
            "pages_border_level", R::kNone, "",
            "Stripe luminance at its borders relative to its centre, 0.2..0.8", "pages_debruijn"),
        nested_field<&ScanConfig::one_shot, &OneShotOptions::marray_spacing>(
            "marray_spacing", R::kNone, "px", "Spot pitch, projector pixels, >= 6", "marray"),
        nested_field<&ScanConfig::one_shot, &OneShotOptions::marray_colours>(
            "marray_colours", R::kNone, "", "Spot colours, 2..6", "marray"),
        nested_field<&ScanConfig::one_shot, &OneShotOptions::marray_window>(
            "marray_window", R::kNone, "", "Window side, 2..3", "marray"),
        nested_field<&ScanConfig::one_shot, &OneShotOptions::marray_min_distance>(
            "marray_min_distance", R::kNone, "", "Hamming distance between any two windows, 1..2",
            "marray"),
        nested_field<&ScanConfig::one_shot, &OneShotOptions::marray_spot_radius>(
            "marray_spot_radius", R::kNone, "px",
            "Spot radius, projector pixels; 0 = 0.3 x spacing", "marray"),
        nested_field<&ScanConfig::one_shot, &OneShotOptions::marray_seed>(
            "marray_seed", R::kNone, "", "Seed of the M-array search", "marray"),
        nested_field<&ScanConfig::one_shot, &OneShotOptions::grey_ramp_black_frame>(
            "grey_ramp_black_frame", R::kNone, "", "A third, black frame removes ambient light",
            "grey_ramp"),
        nested_field<&ScanConfig::one_shot, &OneShotOptions::rainbow_white_reference>(
            "rainbow_white_reference", R::kNone, "",
            "A second, white frame cancels the surface colour", "rainbow"),
        nested_field<&ScanConfig::one_shot, &OneShotOptions::min_signal>(
            "min_signal", R::kNone, "grey", "Signal below this: not decoded, 1..254",
            "one-shot, direct")},
       "Each camera pixel reads `C = A K P(c) + C0` (the survey's radiometric model), then blur, "
       "noise,\n8-bit quantisation. The patterns' own options follow (their ranges are checked "
       "when the pattern is\nbuilt); \"Used by\" names the patterns that read them. See "
       "docs/coded_light.md."});
  return t;
}

}  // namespace

const std::vector<TableSpec>& scenario_schema() {
  static const std::vector<TableSpec> schema = make_schema();
  return schema;
}

const TableSpec* find_section(std::string_view name) {
  for (const TableSpec& t : scenario_schema())
    if (!t.path.empty() && t.path == name) return &t;
  return nullptr;
}

const FieldSpec* find_field(const TableSpec& table, std::string_view name) {
  for (const FieldSpec& f : table.fields)
    if (f.name == name) return &f;
  return nullptr;
}

}  // namespace slvs::inline scenario
