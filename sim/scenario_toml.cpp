// Scenario files: TOML reading (types, unknown keys, enum names), struct validation (ranges,
// finiteness, consistency), overrides, writing, and numeric key access for sweeps.
#include <slvs/sim/scenario_toml.hpp>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <sstream>
#include <variant>

#include <toml++/toml.h>
#include <Eigen/Geometry>

namespace slvs {
namespace {

// ---------------------------------------------------------------------------------------------
// Formatting helpers

[[noreturn]] void fail(const std::string& key, const std::string& what) {
  throw ScenarioError(key + ": " + what);
}

// Shortest representation that reads back to the same double ("0.5", "1e-08", "nan", "-inf").
std::string format_number(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, v);
  return std::string(buffer, result.ptr);
}

// A TOML float literal (always with a '.' or an exponent, so it reads back as a float).
std::string toml_float(double v) {
  std::string s = format_number(v);
  if (std::isfinite(v) && s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}

template <class Vector>
std::string format_vector(const Vector& v, bool toml) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (i > 0) s += ", ";
    s += toml ? toml_float(v[i]) : format_number(v[i]);
  }
  return s + "]";
}

// TOML basic string with escapes; also used to quote values in messages.
std::string quote(std::string_view text) {
  std::string s = "\"";
  for (const char c : text) {
    switch (c) {
      case '"':
        s += "\\\"";
        break;
      case '\\':
        s += "\\\\";
        break;
      case '\n':
        s += "\\n";
        break;
      case '\t':
        s += "\\t";
        break;
      case '\r':
        s += "\\r";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
          char buffer[8];
          std::snprintf(buffer, sizeof buffer, "\\u%04x", static_cast<unsigned>(c));
          s += buffer;
        } else {
          s += c;
        }
    }
  }
  return s + "\"";
}

std::string one_line(std::string_view text) {
  std::string s(text);
  std::replace(s.begin(), s.end(), '\n', ' ');
  std::replace(s.begin(), s.end(), '\r', ' ');
  return s;
}

std::string join(const std::string& path, std::string_view key) {
  return path.empty() ? std::string(key) : path + "." + std::string(key);
}

std::string indexed(const std::string& key, std::size_t i) {
  return key + "[" + std::to_string(i) + "]";
}

// "got ..." part of a type error.
std::string describe(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string:
      return "string " + quote(n.as_string()->get());
    case toml::node_type::integer:
      return "integer " + std::to_string(n.as_integer()->get());
    case toml::node_type::floating_point:
      return "float " + format_number(n.as_floating_point()->get());
    case toml::node_type::boolean:
      return std::string("boolean ") + (n.as_boolean()->get() ? "true" : "false");
    case toml::node_type::array:
      return "an array of " + std::to_string(n.as_array()->size()) + " element" +
             (n.as_array()->size() == 1 ? "" : "s");
    case toml::node_type::table:
      return "a table";
    case toml::node_type::date:
      return "a date";
    case toml::node_type::time:
      return "a time";
    case toml::node_type::date_time:
      return "a date-time";
    default:
      return "nothing";
  }
}

std::string list_names(std::initializer_list<std::string_view> names) {
  std::string s;
  for (const auto name : names) {
    if (!s.empty()) s += ", ";
    s += name;
  }
  return s;
}

// ---------------------------------------------------------------------------------------------
// Reading: types, unknown keys, enum names. Ranges are checked afterwards on the struct.

double number_from(const toml::node& n, const std::string& key) {
  if (const auto* i = n.as_integer()) return static_cast<double>(i->get());
  if (const auto* f = n.as_floating_point()) return f->get();
  fail(key, "must be a number, got " + describe(n));
}

template <int N>
Eigen::Matrix<double, N, 1> vector_from(const toml::node& n, const std::string& key) {
  const auto* array = n.as_array();
  if (array == nullptr || array->size() != static_cast<std::size_t>(N)) {
    fail(key, "must be an array of " + std::to_string(N) + " numbers, got " + describe(n));
  }
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) v[i] = number_from(*array->get(i), indexed(key, i));
  return v;
}

Eigen::Matrix3d matrix_from(const toml::node& n, const std::string& key) {
  const auto* array = n.as_array();
  if (array == nullptr || array->size() != 3) {
    fail(key,
         "must be a 3x3 array of numbers ([[a, b, c], [d, e, f], [g, h, i]]), got " + describe(n));
  }
  Eigen::Matrix3d m;
  for (int i = 0; i < 3; ++i) m.row(i) = vector_from<3>(*array->get(i), indexed(key, i));
  return m;
}

class TableReader {
 public:
  // Rejects any key not in `known` ("<path>.<key>: unknown key (expected one of: ...)").
  TableReader(const toml::table& table, std::string path,
              std::initializer_list<std::string_view> known)
      : table_(table), path_(std::move(path)) {
    for (auto&& [k, v] : table_) {
      const std::string_view name = k.str();
      if (std::find(known.begin(), known.end(), name) == known.end()) {
        const bool is_table =
            v.is_table() || (v.is_array() && !v.as_array()->empty() && v.is_array_of_tables());
        fail(join(path_, name), std::string(is_table ? "unknown table" : "unknown key") +
                                    " (expected one of: " + list_names(known) + ")");
      }
    }
  }

  std::string key(std::string_view name) const { return join(path_, name); }
  const toml::node* node(std::string_view name) const { return table_.get(name); }

  void number(std::string_view name, double& out) const {
    if (const auto* n = node(name)) out = number_from(*n, key(name));
  }

  template <class Int>
  void integer(std::string_view name, Int& out) const {
    const auto* n = node(name);
    if (n == nullptr) return;
    if (const auto* i = n->as_integer()) {
      const std::int64_t v = i->get();
      if (v < static_cast<std::int64_t>(std::numeric_limits<Int>::min()) ||
          v > static_cast<std::int64_t>(std::numeric_limits<Int>::max())) {
        fail(key(name), "out of range, got " + std::to_string(v));
      }
      out = static_cast<Int>(v);
      return;
    }
    fail(key(name), "must be an integer, got " + describe(*n));
  }

  template <int N>
  void vector(std::string_view name, Eigen::Matrix<double, N, 1>& out) const {
    if (const auto* n = node(name)) out = vector_from<N>(*n, key(name));
  }

  void optional_vector(std::string_view name, std::optional<Eigen::Vector3d>& out) const {
    if (const auto* n = node(name)) out = vector_from<3>(*n, key(name));
  }

  void matrix(std::string_view name, Eigen::Matrix3d& out) const {
    if (const auto* n = node(name)) out = matrix_from(*n, key(name));
  }

  void string(std::string_view name, std::string& out) const {
    const auto* n = node(name);
    if (n == nullptr) return;
    const auto* s = n->as_string();
    if (s == nullptr) fail(key(name), "must be a string, got " + describe(*n));
    out = s->get();
  }

  template <class Enum>
  void enumeration(std::string_view name, Enum& out) const {
    const auto* n = node(name);
    if (n == nullptr) return;
    const auto* s = n->as_string();
    if (s == nullptr) {
      fail(key(name), "must be a string (one of: " + enum_names<Enum>() + "), got " + describe(*n));
    }
    const auto value = enum_from_string<Enum>(s->get());
    if (!value) {
      fail(key(name),
           "unknown value " + quote(s->get()) + " (expected one of: " + enum_names<Enum>() + ")");
    }
    out = *value;
  }

  // A sub-table ([path.name]); nullptr if absent.
  const toml::table* table(std::string_view name) const {
    const auto* n = node(name);
    if (n == nullptr) return nullptr;
    if (!n->is_table()) fail(key(name), "must be a table, got " + describe(*n));
    return n->as_table();
  }

  // An array of tables ([[path.name]], or an array of inline tables); empty if absent.
  std::vector<const toml::table*> tables(std::string_view name) const {
    std::vector<const toml::table*> out;
    const auto* n = node(name);
    if (n == nullptr) return out;
    const auto* array = n->as_array();
    if (array == nullptr) {
      fail(key(name), "must be an array of tables ([[" + key(name) + "]]), got " + describe(*n));
    }
    for (std::size_t i = 0; i < array->size(); ++i) {
      const auto* element = array->get(i);
      if (!element->is_table()) {
        fail(indexed(key(name), i), "must be a table, got " + describe(*element));
      }
      out.push_back(element->as_table());
    }
    return out;
  }

 private:
  const toml::table& table_;
  std::string path_;
};

Scenario read_scenario(const toml::table& root) {
  Scenario s;
  const TableReader top(
      root, "",
      {"name", "camera", "sensor", "surface", "task", "controller", "errors", "simulation"});
  top.string("name", s.name);

  if (const auto* t = top.table("camera")) {
    const TableReader r(*t, "camera", {"width", "height", "fx", "fy", "u0", "v0", "k1", "k2"});
    auto& c = s.camera;
    r.integer("width", c.width);
    r.integer("height", c.height);
    r.number("fx", c.fx);
    r.number("fy", c.fy);
    r.number("u0", c.u0);
    r.number("v0", c.v0);
    r.number("k1", c.k1);
    r.number("k2", c.k2);
  }

  if (const auto* t = top.table("sensor")) {
    const TableReader r(*t, "sensor", {"layout", "half_width", "laser"});
    r.enumeration("layout", s.sensor.layout);
    r.number("half_width", s.sensor.half_width);
    const auto lasers = r.tables("laser");
    for (std::size_t i = 0; i < lasers.size(); ++i) {
      const TableReader l(*lasers[i], indexed("sensor.laser", i), {"origin", "direction"});
      LaserConfig laser;
      l.vector("origin", laser.origin);
      l.vector("direction", laser.direction);
      s.sensor.lasers.push_back(laser);
    }
  }

  if (const auto* t = top.table("surface")) {
    const TableReader r(*t, "surface",
                        {"type", "normal", "point", "center", "radius", "axis", "major_direction",
                         "radii", "Q", "q", "q0"});
    auto& f = s.surface;
    r.enumeration("type", f.type);
    r.vector("normal", f.normal);
    r.vector("point", f.point);
    r.vector("center", f.center);
    r.number("radius", f.radius);
    r.vector("axis", f.axis);
    r.vector("major_direction", f.major_direction);
    r.vector("radii", f.radii);
    r.matrix("Q", f.Q);
    r.vector("q", f.q);
    r.number("q0", f.q0);
  }

  if (const auto* t = top.table("task")) {
    const TableReader r(
        *t, "task",
        {"features", "desired_depth", "desired", "initial_position", "initial_rotation_deg",
         "point_coordinates", "desired_position", "desired_rotation_deg", "point", "depth"});
    auto& k = s.task;
    r.enumeration("features", k.features);
    r.number("desired_depth", k.desired_depth);
    r.enumeration("desired", k.desired);
    r.vector("initial_position", k.initial_position);
    r.vector("initial_rotation_deg", k.initial_rotation_deg);
    r.enumeration("point_coordinates", k.point_coordinates);
    r.optional_vector("desired_position", k.desired_position);
    r.optional_vector("desired_rotation_deg", k.desired_rotation_deg);
    const auto points = r.tables("point");
    for (std::size_t i = 0; i < points.size(); ++i) {
      const TableReader p(*points[i], indexed("task.point", i), {"position"});
      if (p.node("position") == nullptr) fail(p.key("position"), "missing (required)");
      Eigen::Vector3d position;
      p.vector("position", position);
      k.points.push_back(position);
    }
    if (const auto* n = r.node("depth")) {
      if (const auto* text = n->as_string()) {
        const auto choice = enum_from_string<DepthChoice>(text->get());
        if (!choice || *choice == DepthChoice::kConstant) {
          fail("task.depth", "unknown value " + quote(text->get()) +
                                 " (expected one of: true, desired, or a number > 0)");
        }
        k.depth = *choice;
        k.depth_value = 0.0;
      } else if (n->is_integer() || n->is_floating_point()) {
        k.depth = DepthChoice::kConstant;
        k.depth_value = number_from(*n, "task.depth");
      } else {
        fail("task.depth", "must be \"true\", \"desired\" or a number, got " + describe(*n));
      }
    }
  }

  if (const auto* t = top.table("controller")) {
    const TableReader r(*t, "controller",
                        {"gain", "interaction", "dof", "gain_at_zero", "gain_slope_at_zero",
                         "max_linear_speed", "max_angular_speed", "singular_threshold"});
    auto& c = s.controller;
    r.number("gain", c.gain);
    r.enumeration("interaction", c.interaction);
    r.enumeration("dof", c.dof);
    r.number("gain_at_zero", c.gain_at_zero);
    r.number("gain_slope_at_zero", c.gain_slope_at_zero);
    r.number("max_linear_speed", c.max_linear_speed);
    r.number("max_angular_speed", c.max_angular_speed);
    r.number("singular_threshold", c.singular_threshold);
  }

  if (const auto* t = top.table("errors")) {
    const TableReader r(*t, "errors",
                        {"sensor_rotation_deg", "sensor_translation", "fx_scale", "fy_scale",
                         "u0_offset", "v0_offset", "hand_eye_rotation_deg", "laser"});
    auto& e = s.errors;
    r.vector("sensor_rotation_deg", e.sensor_rotation_deg);
    r.vector("sensor_translation", e.sensor_translation);
    r.number("fx_scale", e.fx_scale);
    r.number("fy_scale", e.fy_scale);
    r.number("u0_offset", e.u0_offset);
    r.number("v0_offset", e.v0_offset);
    r.vector("hand_eye_rotation_deg", e.hand_eye_rotation_deg);
    const auto lasers = r.tables("laser");
    for (std::size_t i = 0; i < lasers.size(); ++i) {
      const TableReader l(*lasers[i], indexed("errors.laser", i), {"rotation_deg", "translation"});
      LaserErrorConfig error;
      l.vector("rotation_deg", error.rotation_deg);
      l.vector("translation", error.translation);
      e.lasers.push_back(error);
    }
  }

  if (const auto* t = top.table("simulation")) {
    const TableReader r(*t, "simulation",
                        {"mode", "t_final", "period", "rtol", "atol", "tolerance", "max_steps"});
    auto& m = s.simulation;
    r.enumeration("mode", m.mode);
    r.number("t_final", m.t_final);
    r.number("period", m.period);
    r.number("rtol", m.rtol);
    r.number("atol", m.atol);
    r.number("tolerance", m.tolerance);
    r.integer("max_steps", m.max_steps);
  }
  return s;
}

// ---------------------------------------------------------------------------------------------
// Validation on the struct

void check_finite(const std::string& key, double v) {
  if (!std::isfinite(v)) fail(key, "must be a finite number, got " + format_number(v));
}

void check_greater(const std::string& key, double v, double bound, const char* bound_text) {
  check_finite(key, v);
  if (!(v > bound)) fail(key, std::string("must be > ") + bound_text + ", got " + format_number(v));
}

void check_positive(const std::string& key, double v) {
  check_greater(key, v, 0.0, "0");
}

void check_non_negative(const std::string& key, double v) {
  check_finite(key, v);
  if (!(v >= 0.0)) fail(key, "must be >= 0, got " + format_number(v));
}

void check_open_unit(const std::string& key, double v) {
  check_finite(key, v);
  if (!(v > 0.0 && v < 1.0)) fail(key, "must be in (0, 1), got " + format_number(v));
}

template <class Vector>
void check_finite_vector(const std::string& key, const Vector& v) {
  for (Eigen::Index i = 0; i < v.size(); ++i) check_finite(indexed(key, i), v[i]);
}

// Non-zero, then normalised. Idempotent: a vector whose norm is 1 to within a few ulps is kept
// bit for bit, so that validating twice (e.g. write + read) changes nothing.
void check_direction(const std::string& key, Eigen::Vector3d& v) {
  check_finite_vector(key, v);
  // |v|^2 overflows for elements above ~1e154 (the norm is then inf and v / inf = 0): scale by
  // the largest |element| first (exact for every other vector, which is left as it was).
  if (std::isinf(v.norm())) v /= v.cwiseAbs().maxCoeff();
  const double norm = v.norm();
  if (!(norm > 1e-12)) fail(key, "must be a non-zero vector, got " + format_vector(v, false));
  if (std::abs(norm - 1.0) > 8.0 * std::numeric_limits<double>::epsilon()) v /= norm;
}

}  // namespace

void validate_scenario(Scenario& s) {
  // camera
  if (s.camera.width < 1)
    fail("camera.width", "must be >= 1, got " + std::to_string(s.camera.width));
  if (s.camera.height < 1) {
    fail("camera.height", "must be >= 1, got " + std::to_string(s.camera.height));
  }
  check_positive("camera.fx", s.camera.fx);
  check_positive("camera.fy", s.camera.fy);
  check_finite("camera.u0", s.camera.u0);
  check_finite("camera.v0", s.camera.v0);
  check_finite("camera.k1", s.camera.k1);
  check_finite("camera.k2", s.camera.k2);

  // sensor
  check_positive("sensor.half_width", s.sensor.half_width);
  if (s.sensor.layout == SensorLayout::kCross && !s.sensor.lasers.empty()) {
    fail("sensor.laser", "only allowed with layout = \"explicit\" (layout is \"cross\"), got " +
                             std::to_string(s.sensor.lasers.size()) + " lasers");
  }
  if (s.sensor.layout == SensorLayout::kExplicit && s.sensor.lasers.size() < 3) {
    fail("sensor.laser", "layout = \"explicit\" needs at least 3 lasers, got " +
                             std::to_string(s.sensor.lasers.size()));
  }
  for (std::size_t i = 0; i < s.sensor.lasers.size(); ++i) {
    const std::string key = indexed("sensor.laser", i);
    check_finite_vector(key + ".origin", s.sensor.lasers[i].origin);
    check_direction(key + ".direction", s.sensor.lasers[i].direction);
  }

  // surface
  auto& f = s.surface;
  check_direction("surface.normal", f.normal);
  check_finite_vector("surface.point", f.point);
  check_finite_vector("surface.center", f.center);
  check_positive("surface.radius", f.radius);
  check_direction("surface.axis", f.axis);
  check_direction("surface.major_direction", f.major_direction);
  for (int i = 0; i < 2; ++i) check_positive(indexed("surface.radii", i), f.radii[i]);
  for (int i = 0; i < 3; ++i) check_finite_vector(indexed("surface.Q", i), f.Q.row(i));
  for (int i = 0; i < 3; ++i) {
    for (int j = i + 1; j < 3; ++j) {
      if (std::abs(f.Q(i, j) - f.Q(j, i)) > 1e-12) {
        fail("surface.Q", "must be symmetric (within 1e-12), got Q[" + std::to_string(i) + "][" +
                              std::to_string(j) + "] = " + format_number(f.Q(i, j)) + " but Q[" +
                              std::to_string(j) + "][" + std::to_string(i) +
                              "] = " + format_number(f.Q(j, i)));
      }
    }
  }
  Eigen::Matrix3d symmetric = 0.5 * (f.Q + f.Q.transpose());
  // Q + Q' overflows for elements above ~9e307: halve first there (elsewhere the sum is exact
  // and halving first could round subnormal elements).
  if (!symmetric.allFinite()) symmetric = 0.5 * f.Q + 0.5 * f.Q.transpose();
  f.Q = symmetric;
  check_finite_vector("surface.q", f.q);
  check_finite("surface.q0", f.q0);
  if ((f.type == SurfaceType::kEllipticCylinder || f.type == SurfaceType::kHyperbolicCylinder) &&
      !(f.axis.cross(f.major_direction).norm() > 1e-9)) {
    fail("surface.major_direction", "must not be parallel to surface.axis, got " +
                                        format_vector(f.major_direction, false) + " and axis " +
                                        format_vector(f.axis, false));
  }

  // task
  auto& k = s.task;
  check_positive("task.desired_depth", k.desired_depth);
  check_finite_vector("task.initial_position", k.initial_position);
  check_finite_vector("task.initial_rotation_deg", k.initial_rotation_deg);
  if (k.desired_position) check_finite_vector("task.desired_position", *k.desired_position);
  if (k.desired_rotation_deg) {
    check_finite_vector("task.desired_rotation_deg", *k.desired_rotation_deg);
  }
  for (std::size_t i = 0; i < k.points.size(); ++i) {
    check_finite_vector(indexed("task.point", i) + ".position", k.points[i]);
  }
  if (k.features == FeatureSetKind::kObjectPoints && k.points.size() < 4) {
    fail("task.point", "features = \"object_points\" needs at least 4 points, got " +
                           std::to_string(k.points.size()));
  }
  if (k.depth == DepthChoice::kConstant) {
    check_positive("task.depth", k.depth_value);
  } else {
    k.depth_value = 0.0;
  }

  // controller
  auto& c = s.controller;
  check_positive("controller.gain", c.gain);
  check_non_negative("controller.gain_at_zero", c.gain_at_zero);
  if (c.gain_at_zero > 0.0 && c.gain_at_zero < c.gain) {
    fail("controller.gain_at_zero", "must be >= gain (" + format_number(c.gain) +
                                        ") when > 0, got " + format_number(c.gain_at_zero));
  }
  check_non_negative("controller.gain_slope_at_zero", c.gain_slope_at_zero);
  check_non_negative("controller.max_linear_speed", c.max_linear_speed);
  check_non_negative("controller.max_angular_speed", c.max_angular_speed);
  check_open_unit("controller.singular_threshold", c.singular_threshold);

  // errors
  auto& e = s.errors;
  check_finite_vector("errors.sensor_rotation_deg", e.sensor_rotation_deg);
  check_finite_vector("errors.sensor_translation", e.sensor_translation);
  check_positive("errors.fx_scale", e.fx_scale);
  check_positive("errors.fy_scale", e.fy_scale);
  check_finite("errors.u0_offset", e.u0_offset);
  check_finite("errors.v0_offset", e.v0_offset);
  check_finite_vector("errors.hand_eye_rotation_deg", e.hand_eye_rotation_deg);
  if (!e.lasers.empty()) {
    const std::size_t expected =
        s.sensor.layout == SensorLayout::kCross ? 4 : s.sensor.lasers.size();
    if (e.lasers.size() != expected) {
      fail("errors.laser", "must have exactly one entry per laser (" + std::to_string(expected) +
                               "), got " + std::to_string(e.lasers.size()));
    }
  }
  for (std::size_t i = 0; i < e.lasers.size(); ++i) {
    const std::string key = indexed("errors.laser", i);
    check_finite_vector(key + ".rotation_deg", e.lasers[i].rotation_deg);
    check_finite_vector(key + ".translation", e.lasers[i].translation);
  }

  // simulation
  auto& m = s.simulation;
  check_positive("simulation.t_final", m.t_final);
  check_positive("simulation.period", m.period);
  if (m.period > m.t_final) {
    fail("simulation.period",
         "must be <= t_final (" + format_number(m.t_final) + "), got " + format_number(m.period));
  }
  check_open_unit("simulation.rtol", m.rtol);
  check_positive("simulation.atol", m.atol);
  check_positive("simulation.tolerance", m.tolerance);
  if (m.max_steps < 1) {
    fail("simulation.max_steps", "must be >= 1, got " + std::to_string(m.max_steps));
  }
}

namespace {

// ---------------------------------------------------------------------------------------------
// Key paths: "a.b[1].c[0][2]"

struct PathSegment {
  std::string name;
  std::vector<std::size_t> indices;
};

std::vector<PathSegment> parse_key_path(std::string_view key, const std::string& context) {
  auto bad = [&](const std::string& why) {
    fail(context, "invalid key " + quote(key) + ": " + why);
  };
  std::vector<PathSegment> path;
  std::size_t i = 0;
  if (key.empty()) bad("empty key");
  while (true) {
    PathSegment segment;
    while (i < key.size() &&
           (std::isalnum(static_cast<unsigned char>(key[i])) || key[i] == '_' || key[i] == '-')) {
      segment.name += key[i++];
    }
    if (segment.name.empty()) bad("empty or invalid name at position " + std::to_string(i));
    while (i < key.size() && key[i] == '[') {
      const std::size_t close = key.find(']', i);
      if (close == std::string_view::npos) bad("missing ']'");
      const std::string_view digits = key.substr(i + 1, close - i - 1);
      std::size_t index = 0;
      const auto result = std::from_chars(digits.data(), digits.data() + digits.size(), index);
      if (digits.empty() || result.ec != std::errc() ||
          result.ptr != digits.data() + digits.size()) {
        bad("index " + quote(digits) + " is not a non-negative integer");
      }
      segment.indices.push_back(index);
      i = close + 1;
    }
    path.push_back(std::move(segment));
    if (i == key.size()) break;
    if (key[i] != '.') bad("unexpected character '" + std::string(1, key[i]) + "'");
    ++i;
  }
  return path;
}

std::string_view trim(std::string_view text) {
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first == std::string_view::npos) return {};
  const auto last = text.find_last_not_of(" \t\r\n");
  return text.substr(first, last - first + 1);
}

std::string parse_error_message(const toml::parse_error& e, std::string_view source_name) {
  return std::string(source_name) + ":" + std::to_string(e.source().begin.line) + ":" +
         std::to_string(e.source().begin.column) + ": invalid TOML: " + one_line(e.description());
}

// The struct defaults as a table: arrays an override indexes but the text does not set start
// from here.
const toml::table& default_table() {
  static const toml::table table =
      toml::parse(std::string_view(scenario_to_toml(Scenario{})), std::string_view("defaults"));
  return table;
}

void apply_override(toml::table& root, const std::string& text) {
  const std::string context = "override " + quote(text);
  const auto equals = text.find('=');
  if (equals == std::string::npos) fail(context, "expected key=value");
  const std::string_view key = trim(std::string_view(text).substr(0, equals));
  const std::string_view value = trim(std::string_view(text).substr(equals + 1));
  if (key.empty()) fail(context, "empty key");
  if (value.empty()) fail(context, "empty value");
  const auto path = parse_key_path(key, context);

  const std::string source = "v = " + std::string(value);
  toml::table parsed;
  try {
    parsed = toml::parse(std::string_view(source), std::string_view("override"));
  } catch (const toml::parse_error& e) {
    const bool bare_word = std::all_of(value.begin(), value.end(), [](char c) {
      return std::isalpha(static_cast<unsigned char>(c)) || c == '_';
    });
    fail(context, "invalid TOML value: " + one_line(e.description()) +
                      (bare_word ? " (strings must be quoted, e.g. " + std::string(key) + "=\"" +
                                       std::string(value) + "\")"
                                 : std::string()));
  }
  if (parsed.size() != 1 || parsed.get("v") == nullptr) {
    fail(context, "invalid TOML value: expected a single value");
  }
  const toml::node& new_value = *parsed.get("v");

  toml::node* current = &root;
  const toml::node* fallback = &default_table();
  std::string walked;
  for (std::size_t s = 0; s < path.size(); ++s) {
    const PathSegment& segment = path[s];
    const bool last_segment = s + 1 == path.size();
    toml::table* table = current->as_table();
    if (table == nullptr) fail(context, quote(walked) + " is not a table");
    const toml::node* fallback_child = fallback != nullptr && fallback->is_table()
                                           ? fallback->as_table()->get(segment.name)
                                           : nullptr;
    walked = join(walked, segment.name);
    if (last_segment && segment.indices.empty()) {
      table->insert_or_assign(segment.name, new_value);
      return;
    }
    toml::node* child = table->get(segment.name);
    if (child == nullptr) {
      if (!segment.indices.empty()) {
        if (fallback_child == nullptr)
          fail(context, quote(walked) + " is not set, cannot index it");
        table->insert_or_assign(segment.name, *fallback_child);
      } else {
        table->insert_or_assign(segment.name, toml::table{});
      }
      child = table->get(segment.name);
    }
    fallback = fallback_child;
    for (std::size_t k = 0; k < segment.indices.size(); ++k) {
      toml::array* array = child->as_array();
      if (array == nullptr) fail(context, quote(walked) + " is not an array");
      const std::size_t index = segment.indices[k];
      if (index >= array->size()) {
        fail(context, "index " + std::to_string(index) + " out of range for " + quote(walked) +
                          " (" + std::to_string(array->size()) + " elements)");
      }
      walked = indexed(walked, index);
      fallback =
          fallback != nullptr && fallback->is_array() ? fallback->as_array()->get(index) : nullptr;
      if (last_segment && k + 1 == segment.indices.size()) {
        array->replace(array->cbegin() + static_cast<std::ptrdiff_t>(index), new_value);
        return;
      }
      child = array->get(index);
    }
    current = child;
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Public entry points

Scenario parse_scenario(std::string_view toml_text, const std::vector<std::string>& overrides,
                        std::string_view source_name) {
  toml::table root;
  try {
    root = toml::parse(toml_text, source_name);
  } catch (const toml::parse_error& e) {
    throw ScenarioError(parse_error_message(e, source_name));
  }
  for (const auto& text : overrides) apply_override(root, text);
  Scenario s = read_scenario(root);
  validate_scenario(s);
  return s;
}

Scenario load_scenario_file(const std::filesystem::path& path,
                            const std::vector<std::string>& overrides) {
  const std::string context = "scenario file '" + path.string() + "'";
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) fail(context, "cannot open (is a directory)");
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(context, std::string("cannot open (") + std::strerror(errno) + ")");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) fail(context, std::string("cannot read (") + std::strerror(errno) + ")");
  return parse_scenario(text.str(), overrides, path.string());
}

std::string scenario_to_toml(const Scenario& s) {
  std::string out;
  auto line = [&out](std::string_view key, const std::string& value) {
    out += key;
    out += " = ";
    out += value;
    out += '\n';
  };
  auto number = [&](std::string_view key, double v) { line(key, toml_float(v)); };
  auto vector = [&](std::string_view key, const auto& v) { line(key, format_vector(v, true)); };
  auto name = [&](std::string_view key, const char* v) { line(key, quote(v)); };

  out += "# slvs scenario (every key written; see docs/scenario.md)\n";
  line("name", quote(s.name));

  out += "\n[camera]\n";
  line("width", std::to_string(s.camera.width));
  line("height", std::to_string(s.camera.height));
  number("fx", s.camera.fx);
  number("fy", s.camera.fy);
  number("u0", s.camera.u0);
  number("v0", s.camera.v0);
  number("k1", s.camera.k1);
  number("k2", s.camera.k2);

  out += "\n[sensor]\n";
  name("layout", to_string(s.sensor.layout));
  number("half_width", s.sensor.half_width);
  for (const auto& laser : s.sensor.lasers) {
    out += "\n[[sensor.laser]]\n";
    vector("origin", laser.origin);
    vector("direction", laser.direction);
  }

  out += "\n[surface]\n";
  const auto& f = s.surface;
  name("type", to_string(f.type));
  vector("normal", f.normal);
  vector("point", f.point);
  vector("center", f.center);
  number("radius", f.radius);
  vector("axis", f.axis);
  vector("major_direction", f.major_direction);
  vector("radii", f.radii);
  line("Q", "[" + format_vector(Eigen::Vector3d(f.Q.row(0).transpose()), true) + ", " +
                format_vector(Eigen::Vector3d(f.Q.row(1).transpose()), true) + ", " +
                format_vector(Eigen::Vector3d(f.Q.row(2).transpose()), true) + "]");
  vector("q", f.q);
  number("q0", f.q0);

  out += "\n[task]\n";
  const auto& k = s.task;
  name("features", to_string(k.features));
  number("desired_depth", k.desired_depth);
  name("desired", to_string(k.desired));
  vector("initial_position", k.initial_position);
  vector("initial_rotation_deg", k.initial_rotation_deg);
  name("point_coordinates", to_string(k.point_coordinates));
  if (k.desired_position) {
    vector("desired_position", *k.desired_position);
  } else {
    out += "# desired_position: not set\n";
  }
  if (k.desired_rotation_deg) {
    vector("desired_rotation_deg", *k.desired_rotation_deg);
  } else {
    out += "# desired_rotation_deg: not set\n";
  }
  if (k.depth == DepthChoice::kConstant) {
    number("depth", k.depth_value);
  } else {
    name("depth", to_string(k.depth));
  }
  for (const auto& point : k.points) {
    out += "\n[[task.point]]\n";
    vector("position", point);
  }

  out += "\n[controller]\n";
  const auto& c = s.controller;
  number("gain", c.gain);
  name("interaction", to_string(c.interaction));
  name("dof", to_string(c.dof));
  number("gain_at_zero", c.gain_at_zero);
  number("gain_slope_at_zero", c.gain_slope_at_zero);
  number("max_linear_speed", c.max_linear_speed);
  number("max_angular_speed", c.max_angular_speed);
  number("singular_threshold", c.singular_threshold);

  out += "\n[errors]\n";
  const auto& e = s.errors;
  vector("sensor_rotation_deg", e.sensor_rotation_deg);
  vector("sensor_translation", e.sensor_translation);
  number("fx_scale", e.fx_scale);
  number("fy_scale", e.fy_scale);
  number("u0_offset", e.u0_offset);
  number("v0_offset", e.v0_offset);
  vector("hand_eye_rotation_deg", e.hand_eye_rotation_deg);
  for (const auto& error : e.lasers) {
    out += "\n[[errors.laser]]\n";
    vector("rotation_deg", error.rotation_deg);
    vector("translation", error.translation);
  }

  out += "\n[simulation]\n";
  const auto& m = s.simulation;
  name("mode", to_string(m.mode));
  number("t_final", m.t_final);
  number("period", m.period);
  number("rtol", m.rtol);
  number("atol", m.atol);
  number("tolerance", m.tolerance);
  line("max_steps", std::to_string(m.max_steps));
  return out;
}

// ---------------------------------------------------------------------------------------------
// Numeric key access

namespace {

struct DepthSlot {
  DepthChoice* choice;
  double* value;
};

// A field of the struct, as named in the file. monostate = a known key that is not numeric.
using Field = std::variant<std::monostate, double*, int*, long*, Eigen::Vector3d*, Eigen::Vector2d*,
                           Eigen::Matrix3d*, std::optional<Eigen::Vector3d>*, DepthSlot>;

// A resolved number.
struct NumberSlot {
  double* real = nullptr;
  int* int_value = nullptr;
  long* long_value = nullptr;
  DepthSlot depth{nullptr, nullptr};
};

std::optional<Field> section_field(Scenario& s, std::string_view section, std::string_view name) {
  using F = std::optional<Field>;
  const F non_numeric = Field(std::monostate{});
  if (section == "camera") {
    auto& c = s.camera;
    if (name == "width") return F(&c.width);
    if (name == "height") return F(&c.height);
    if (name == "fx") return F(&c.fx);
    if (name == "fy") return F(&c.fy);
    if (name == "u0") return F(&c.u0);
    if (name == "v0") return F(&c.v0);
    if (name == "k1") return F(&c.k1);
    if (name == "k2") return F(&c.k2);
  } else if (section == "sensor") {
    if (name == "layout") return non_numeric;
    if (name == "half_width") return F(&s.sensor.half_width);
  } else if (section == "surface") {
    auto& f = s.surface;
    if (name == "type") return non_numeric;
    if (name == "normal") return F(&f.normal);
    if (name == "point") return F(&f.point);
    if (name == "center") return F(&f.center);
    if (name == "radius") return F(&f.radius);
    if (name == "axis") return F(&f.axis);
    if (name == "major_direction") return F(&f.major_direction);
    if (name == "radii") return F(&f.radii);
    if (name == "Q") return F(&f.Q);
    if (name == "q") return F(&f.q);
    if (name == "q0") return F(&f.q0);
  } else if (section == "task") {
    auto& k = s.task;
    if (name == "features" || name == "desired" || name == "point_coordinates") {
      return non_numeric;
    }
    if (name == "desired_depth") return F(&k.desired_depth);
    if (name == "initial_position") return F(&k.initial_position);
    if (name == "initial_rotation_deg") return F(&k.initial_rotation_deg);
    if (name == "desired_position") return F(&k.desired_position);
    if (name == "desired_rotation_deg") return F(&k.desired_rotation_deg);
    if (name == "depth") return F(DepthSlot{&k.depth, &k.depth_value});
  } else if (section == "controller") {
    auto& c = s.controller;
    if (name == "interaction" || name == "dof") return non_numeric;
    if (name == "gain") return F(&c.gain);
    if (name == "gain_at_zero") return F(&c.gain_at_zero);
    if (name == "gain_slope_at_zero") return F(&c.gain_slope_at_zero);
    if (name == "max_linear_speed") return F(&c.max_linear_speed);
    if (name == "max_angular_speed") return F(&c.max_angular_speed);
    if (name == "singular_threshold") return F(&c.singular_threshold);
  } else if (section == "errors") {
    auto& e = s.errors;
    if (name == "sensor_rotation_deg") return F(&e.sensor_rotation_deg);
    if (name == "sensor_translation") return F(&e.sensor_translation);
    if (name == "fx_scale") return F(&e.fx_scale);
    if (name == "fy_scale") return F(&e.fy_scale);
    if (name == "u0_offset") return F(&e.u0_offset);
    if (name == "v0_offset") return F(&e.v0_offset);
    if (name == "hand_eye_rotation_deg") return F(&e.hand_eye_rotation_deg);
  } else if (section == "simulation") {
    auto& m = s.simulation;
    if (name == "mode") return non_numeric;
    if (name == "t_final") return F(&m.t_final);
    if (name == "period") return F(&m.period);
    if (name == "rtol") return F(&m.rtol);
    if (name == "atol") return F(&m.atol);
    if (name == "tolerance") return F(&m.tolerance);
    if (name == "max_steps") return F(&m.max_steps);
  }
  return std::nullopt;
}

NumberSlot resolve_number(Scenario& s, std::string_view key_text) {
  const std::string key(key_text);
  const auto path = parse_key_path(key_text, key);
  auto bad = [&](const std::string& why) { fail(key, why); };
  constexpr std::string_view kSections[] = {"camera",     "sensor", "surface",   "task",
                                            "controller", "errors", "simulation"};
  const bool is_section =
      std::find(std::begin(kSections), std::end(kSections), path[0].name) != std::end(kSections);
  if (path.size() == 1) {
    if (path[0].name == "name" && path[0].indices.empty()) bad("not a numeric key");
    if (is_section) bad("is a table, not a number");
    bad("unknown key");
  }
  if (!is_section) bad("unknown key");
  if (!path[0].indices.empty()) bad(quote(path[0].name) + " is not an array");

  // Entries of arrays of tables: sensor.laser[i].*, task.point[i].*, errors.laser[i].*.
  const std::string& section = path[0].name;
  const PathSegment& member = path[1];
  std::optional<Field> field;
  const PathSegment* last = &member;
  auto entry_index = [&](std::size_t count, const char* example) {
    if (member.indices.size() != 1) {
      bad(std::string("select one entry and one of its keys, e.g. ") + example);
    }
    if (path.size() != 3) bad(std::string("expected a key of the entry, e.g. ") + example);
    const std::size_t i = member.indices[0];
    if (i >= count) {
      bad("index " + std::to_string(i) + " out of range (" + std::to_string(count) + " entries)");
    }
    last = &path[2];
    return i;
  };
  if (section == "sensor" && member.name == "laser") {
    auto& laser = s.sensor.lasers[entry_index(s.sensor.lasers.size(), "sensor.laser[0].origin[0]")];
    if (last->name == "origin") field = Field(&laser.origin);
    if (last->name == "direction") field = Field(&laser.direction);
  } else if (section == "task" && member.name == "point") {
    auto& point = s.task.points[entry_index(s.task.points.size(), "task.point[0].position[0]")];
    if (last->name == "position") field = Field(&point);
  } else if (section == "errors" && member.name == "laser") {
    auto& error =
        s.errors.lasers[entry_index(s.errors.lasers.size(), "errors.laser[0].rotation_deg[0]")];
    if (last->name == "rotation_deg") field = Field(&error.rotation_deg);
    if (last->name == "translation") field = Field(&error.translation);
  } else {
    if (path.size() != 2) bad("unknown key");
    field = section_field(s, section, member.name);
  }
  if (!field) bad("unknown key");

  const auto& indices = last->indices;
  auto element = [&](std::size_t size) {
    if (indices.size() != 1) {
      const std::size_t dot = key.rfind('.');
      const std::string base = key.substr(0, key.find('[', dot == std::string::npos ? 0 : dot));
      bad("is an array of " + std::to_string(size) + " numbers; select an element, e.g. " +
          indexed(base, 0));
    }
    if (indices[0] >= size) {
      bad("index " + std::to_string(indices[0]) + " out of range (" + std::to_string(size) +
          " elements)");
    }
    return static_cast<Eigen::Index>(indices[0]);
  };
  auto scalar = [&]() {
    if (!indices.empty()) bad("is a number, not an array");
  };
  NumberSlot slot;
  std::visit(
      [&](auto&& f) {
        using T = std::decay_t<decltype(f)>;
        if constexpr (std::is_same_v<T, std::monostate>) {
          bad("not a numeric key");
        } else if constexpr (std::is_same_v<T, double*>) {
          scalar();
          slot.real = f;
        } else if constexpr (std::is_same_v<T, int*>) {
          scalar();
          slot.int_value = f;
        } else if constexpr (std::is_same_v<T, long*>) {
          scalar();
          slot.long_value = f;
        } else if constexpr (std::is_same_v<T, DepthSlot>) {
          scalar();
          slot.depth = f;
        } else if constexpr (std::is_same_v<T, Eigen::Matrix3d*>) {
          if (indices.size() != 2) bad("is a 3x3 matrix; select an element, e.g. surface.Q[0][1]");
          if (indices[0] >= 3 || indices[1] >= 3) bad("index out of range (3x3 matrix)");
          slot.real =
              &(*f)(static_cast<Eigen::Index>(indices[0]), static_cast<Eigen::Index>(indices[1]));
        } else if constexpr (std::is_same_v<T, std::optional<Eigen::Vector3d>*>) {
          if (!f->has_value()) bad("is not set in this scenario");
          slot.real = &(**f)[element(3)];
        } else {
          slot.real = &(*f)[element(static_cast<std::size_t>(f->size()))];
        }
      },
      *field);
  return slot;
}

// "a+b+c" -> {"a", "b", "c"} (linked keys); a plain key -> {key}.
std::vector<std::string_view> linked_keys(std::string_view key) {
  std::vector<std::string_view> keys;
  for (;;) {
    const auto plus = key.find('+');
    keys.push_back(key.substr(0, plus));
    if (plus == std::string_view::npos) break;
    key.remove_prefix(plus + 1);
  }
  return keys;
}

double single_scenario_number(const Scenario& s, std::string_view key) {
  // resolve_number only takes addresses; nothing is written through them here.
  const NumberSlot slot = resolve_number(const_cast<Scenario&>(s), key);
  if (slot.real != nullptr) return *slot.real;
  if (slot.int_value != nullptr) return *slot.int_value;
  if (slot.long_value != nullptr) return static_cast<double>(*slot.long_value);
  if (*slot.depth.choice != DepthChoice::kConstant) {
    fail(std::string(key), "is " + quote(to_string(*slot.depth.choice)) + ", not a number");
  }
  return *slot.depth.value;
}

Scenario with_single_scenario_number(const Scenario& s, std::string_view key, double value) {
  Scenario out = s;
  const NumberSlot slot = resolve_number(out, key);
  auto integral = [&](double lo, double hi) {
    if (!std::isfinite(value) || value != std::floor(value)) {
      fail(std::string(key), "must be an integer, got " + format_number(value));
    }
    if (value < lo || value > hi)
      fail(std::string(key), "out of range, got " + format_number(value));
  };
  if (slot.real != nullptr) {
    *slot.real = value;
  } else if (slot.int_value != nullptr) {
    integral(std::numeric_limits<int>::min(), std::numeric_limits<int>::max());
    *slot.int_value = static_cast<int>(value);
  } else if (slot.long_value != nullptr) {
    integral(-9.2e18, 9.2e18);
    *slot.long_value = static_cast<long>(value);
  } else {
    *slot.depth.choice = DepthChoice::kConstant;
    *slot.depth.value = value;
  }
  validate_scenario(out);
  return out;
}

}  // namespace

double scenario_number(const Scenario& s, std::string_view key) {
  const std::vector<std::string_view> keys = linked_keys(key);
  const double first = single_scenario_number(s, keys.front());
  for (std::size_t i = 1; i < keys.size(); ++i) {
    const double other = single_scenario_number(s, keys[i]);
    if (other != first)
      fail(std::string(key), "linked keys differ in the scenario (" + std::string(keys.front()) +
                                 " = " + format_number(first) + ", " + std::string(keys[i]) +
                                 " = " + format_number(other) + ")");
  }
  return first;
}

Scenario with_scenario_number(const Scenario& s, std::string_view key, double value) {
  Scenario out = s;
  for (std::string_view k : linked_keys(key)) out = with_single_scenario_number(out, k, value);
  return out;
}

}  // namespace slvs
