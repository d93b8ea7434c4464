// validate_scenario (scenario_toml.hpp): every key's range rule from the schema
// (scenario_fields.hpp), then the rules that tie keys together (the consistency checks below).
#include <cmath>
#include <limits>

#include <Eigen/Geometry>

#include <slvs/scenario/scenario_fields.hpp>
#include <slvs/scenario/scenario_text.hpp>
#include <slvs/scenario/scenario_toml.hpp>

namespace slvs::inline scenario {
namespace {

void check_finite(const std::string& key, double v) {
  if (!std::isfinite(v)) fail(key, "must be a finite number, got " + shortest_number(v));
}

void check_number(const std::string& key, double v, FieldRule rule) {
  check_finite(key, v);
  switch (rule) {
    case FieldRule::kPositive:
      if (!(v > 0.0)) fail(key, "must be > 0, got " + shortest_number(v));
      break;
    case FieldRule::kNonNegative:
      if (!(v >= 0.0)) fail(key, "must be >= 0, got " + shortest_number(v));
      break;
    case FieldRule::kOpenUnit:
      if (!(v > 0.0 && v < 1.0)) fail(key, "must be in (0, 1), got " + shortest_number(v));
      break;
    default:
      break;
  }
}

// Each element by the rule (indexed keys in messages).
template <class Vector>
void check_elements(const std::string& key, const Vector& v, FieldRule rule) {
  for (Eigen::Index i = 0; i < v.size(); ++i)
    check_number(indexed(key, std::size_t(i)), v[i], rule);
}

// Non-zero, then normalised. Idempotent: a vector whose norm is 1 to within a few ulps is kept
// bit for bit, so that validating twice (e.g. write + read) changes nothing.
void check_direction(const std::string& key, Eigen::Vector3d& v) {
  check_elements(key, v, FieldRule::kFinite);
  // |v|^2 overflows for elements above ~1e154 (the norm is then inf and v / inf = 0): scale by
  // the largest |element| first (exact for every other vector, which is left as it was).
  if (std::isinf(v.norm())) v /= v.cwiseAbs().maxCoeff();
  const double norm = v.norm();
  if (!(norm > 1e-12)) fail(key, "must be a non-zero vector, got " + format_vector(v, false));
  if (std::abs(norm - 1.0) > 8.0 * std::numeric_limits<double>::epsilon()) v /= norm;
}

// Finite, symmetric within 1e-12, then symmetrised.
void check_symmetric(const std::string& key, Eigen::Matrix3d& Q) {
  for (int i = 0; i < 3; ++i)
    check_elements(indexed(key, std::size_t(i)), Eigen::Vector3d(Q.row(i).transpose()),
                   FieldRule::kFinite);
  for (int i = 0; i < 3; ++i) {
    for (int j = i + 1; j < 3; ++j) {
      if (std::abs(Q(i, j) - Q(j, i)) > 1e-12) {
        fail(key, "must be symmetric (within 1e-12), got Q[" + std::to_string(i) + "][" +
                      std::to_string(j) + "] = " + shortest_number(Q(i, j)) + " but Q[" +
                      std::to_string(j) + "][" + std::to_string(i) +
                      "] = " + shortest_number(Q(j, i)));
      }
    }
  }
  Eigen::Matrix3d symmetric = 0.5 * (Q + Q.transpose());
  // Q + Q' overflows for elements above ~9e307: halve first there (elsewhere the sum is exact
  // and halving first could round subnormal elements).
  if (!symmetric.allFinite()) symmetric = 0.5 * Q + 0.5 * Q.transpose();
  Q = symmetric;
}

void check_field(const std::string& key, const FieldSpec& f, const FieldRef& ref) {
  std::visit(
      [&](auto r) {
        using R = decltype(r);
        if constexpr (std::is_same_v<R, int*> || std::is_same_v<R, long*>) {
          if (f.rule == FieldRule::kAtLeastOne && *r < 1)
            fail(key, "must be >= 1, got " + std::to_string(*r));
        } else if constexpr (std::is_same_v<R, double*>) {
          check_number(key, *r, f.rule);
        } else if constexpr (std::is_same_v<R, Eigen::Vector2d*>) {
          check_elements(key, *r, f.rule);
        } else if constexpr (std::is_same_v<R, Eigen::Vector3d*>) {
          if (f.rule == FieldRule::kDirection)
            check_direction(key, *r);
          else
            check_elements(key, *r, f.rule);
        } else if constexpr (std::is_same_v<R, std::optional<Eigen::Vector3d>*>) {
          if (r->has_value()) check_elements(key, **r, f.rule);
        } else if constexpr (std::is_same_v<R, Eigen::Matrix3d*>) {
          if (f.rule == FieldRule::kSymmetric)
            check_symmetric(key, *r);
          else
            for (int i = 0; i < 3; ++i)
              check_elements(indexed(key, std::size_t(i)), Eigen::Vector3d(r->row(i).transpose()),
                             f.rule);
        } else if constexpr (std::is_same_v<R, DepthRef>) {
          if (*r.choice == DepthChoice::kConstant)
            check_number(key, *r.value, f.rule);
          else
            *r.value = 0.0;
        }
      },
      ref);
}

void check_sensor_lasers(const Scenario& s);
void check_errors_lasers(const Scenario& s);

// The keys of one table by their rules, in order; an array of tables has its count checked
// (check_*_lasers) before its entries.
void check_table(const Scenario& s, const std::string& path, const TableSpec& spec, void* owner) {
  for (const FieldSpec& f : spec.fields) {
    const std::string key = join(path, f.name);
    if (f.type == FieldType::kTables) {
      if (key == "sensor.laser") check_sensor_lasers(s);
      if (key == "errors.laser") check_errors_lasers(s);
      for (std::size_t i = 0; i < f.tables.size(owner); ++i)
        check_table(s, indexed(key, i), *f.entry, f.tables.at(owner, i));
      continue;
    }
    check_field(key, f, f.ref(owner));
  }
}

// ---- the rules that tie keys together, by section ---------------------------------------------

void check_sensor_lasers(const Scenario& s) {
  if (s.sensor.layout == SensorLayout::kCross && !s.sensor.lasers.empty()) {
    fail("sensor.laser", "only allowed with layout = \"explicit\" (layout is \"cross\"), got " +
                             std::to_string(s.sensor.lasers.size()) + " lasers");
  }
  if (s.sensor.layout == SensorLayout::kExplicit && s.sensor.lasers.size() < 3) {
    fail("sensor.laser", "layout = \"explicit\" needs at least 3 lasers, got " +
                             std::to_string(s.sensor.lasers.size()));
  }
}

void check_surface(const Scenario& s) {
  const SurfaceConfig& f = s.surface;
  if ((f.type == SurfaceType::kEllipticCylinder || f.type == SurfaceType::kHyperbolicCylinder) &&
      !(f.axis.cross(f.major_direction).norm() > 1e-9)) {
    fail("surface.major_direction", "must not be parallel to surface.axis, got " +
                                        format_vector(f.major_direction, false) + " and axis " +
                                        format_vector(f.axis, false));
  }
}

void check_task(const Scenario& s) {
  if (s.task.features == FeatureSetKind::kObjectPoints && s.task.points.size() < 4) {
    fail("task.point", "features = \"object_points\" needs at least 4 points, got " +
                           std::to_string(s.task.points.size()));
  }
}

void check_controller(const Scenario& s) {
  const ControllerConfig& c = s.controller;
  if (c.gain_at_zero > 0.0 && c.gain_at_zero < c.gain) {
    fail("controller.gain_at_zero", "must be >= gain (" + shortest_number(c.gain) +
                                        ") when > 0, got " + shortest_number(c.gain_at_zero));
  }
}

void check_errors_lasers(const Scenario& s) {
  if (s.errors.lasers.empty()) return;
  const std::size_t expected = s.sensor.layout == SensorLayout::kCross ? 4 : s.sensor.lasers.size();
  if (s.errors.lasers.size() != expected) {
    fail("errors.laser", "must have exactly one entry per laser (" + std::to_string(expected) +
                             "), got " + std::to_string(s.errors.lasers.size()));
  }
}

void check_simulation(const Scenario& s) {
  const SimulationConfig& m = s.simulation;
  if (m.period > m.t_final) {
    fail("simulation.period", "must be <= t_final (" + shortest_number(m.t_final) + "), got " +
                                  shortest_number(m.period));
  }
}

}  // namespace

void validate_scenario(Scenario& s) {
  // Each section's keys, then the rules that tie them to others.
  using Check = void (*)(const Scenario&);
  const std::pair<std::string_view, Check> ties[] = {{"surface", check_surface},
                                                     {"task", check_task},
                                                     {"controller", check_controller},
                                                     {"simulation", check_simulation}};
  for (const TableSpec& section : scenario_schema()) {
    check_table(s, std::string(section.path), section, section.of(s));
    for (const auto& [name, check] : ties)
      if (name == section.path) check(s);
  }
}

}  // namespace slvs::inline scenario
