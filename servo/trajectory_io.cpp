#include <slvs/servo/trajectory_io.hpp>

#include <cmath>
#include <cstdio>

namespace slvs::inline servo {
namespace {

std::size_t spot_count(const ServoSystem& sys) {
  return sys.object_task ? sys.object_points_world.size() : sys.true_sensor.size();
}

bool has_pixel(SpotStatus status) {
  return status == SpotStatus::kVisible || status == SpotStatus::kOutsideImage;
}

class Row {
 public:
  explicit Row(std::string& out) : out_(out) {}
  void number(double v) {
    separate();
    out_ += format_number(v);
  }
  void text(const std::string& v) {
    separate();
    out_ += v;
  }
  void empty(std::size_t count = 1) {
    for (std::size_t i = 0; i < count; ++i) separate();
  }
  template <class Vector>
  void numbers(const Vector& v) {
    for (Eigen::Index i = 0; i < v.size(); ++i) number(v(i));
  }
  void end() { out_ += '\n'; }

 private:
  void separate() {
    if (!first_) out_ += ',';
    first_ = false;
  }
  std::string& out_;
  bool first_ = true;
};

}  // namespace

std::string format_number(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  return buffer;
}

std::vector<std::string> trajectory_csv_columns(const ServoSystem& sys) {
  std::vector<std::string> c{"t", "px", "py", "pz", "rx", "ry", "rz", "alpha", "beta", "gamma"};
  for (const auto& name : sys.feature_names) c.push_back("s_" + name);
  for (const auto& name : sys.feature_names) c.push_back("e_" + name);
  for (const char* name : {"v_vx", "v_vy", "v_vz", "v_wx", "v_wy", "v_wz"}) c.push_back(name);
  const std::size_t n = spot_count(sys);
  auto numbered = [](const char* prefix, std::size_t k) {
    std::string name(prefix);
    name += std::to_string(k);
    return name;
  };
  for (std::size_t k = 1; k <= n; ++k) {
    c.push_back(numbered("u", k));
    c.push_back(numbered("v", k));
  }
  for (std::size_t k = 1; k <= n; ++k) c.push_back(numbered("status", k));
  c.push_back("tilt_deg");
  c.push_back("depth");
  return c;
}

std::string trajectory_csv(const ServoSystem& sys, const SimulationResult& result) {
  const bool has_pose = result.summary.final_position.has_value();
  const std::size_t dim = sys.feature_names.size();
  const std::size_t n = spot_count(sys);
  std::string out;
  {
    Row header(out);
    for (const auto& c : trajectory_csv_columns(sys)) header.text(c);
    header.end();
  }
  for (const SimulationSample& sample : result.samples) {
    const Evaluation& ev = sample.evaluation;
    Row row(out);
    row.number(sample.t);
    if (has_pose) {
      row.numbers(sample.pose.p);
      row.numbers(Eigen::Vector3d(so3_log<double>(sample.pose.R) / kDegToRad));
    } else {
      row.empty(6);
    }
    if (sys.surface_is_plane) {
      row.number(sample.plane.alpha);
      row.number(sample.plane.beta);
      row.number(sample.plane.gamma);
    } else {
      row.empty(3);
    }
    const bool features =
        ev.valid && std::size_t(ev.s.size()) == dim && std::size_t(ev.e.size()) == dim;
    if (features) {
      row.numbers(ev.s);
      row.numbers(ev.e);
      row.numbers(ev.v_applied);
    } else {
      row.empty(2 * dim + 6);
    }
    for (std::size_t k = 0; k < n; ++k) {
      if (k < ev.pixels.size() && k < ev.statuses.size() && has_pixel(ev.statuses[k])) {
        row.number(ev.pixels[k].x());
        row.number(ev.pixels[k].y());
      } else {
        row.empty(2);
      }
    }
    for (std::size_t k = 0; k < n; ++k) {
      if (k < ev.statuses.size())
        row.text(to_string(ev.statuses[k]));
      else
        row.empty();
    }
    row.number(ev.tilt_deg);
    row.number(ev.depth);
    row.end();
  }
  return out;
}

}  // namespace slvs::inline servo
