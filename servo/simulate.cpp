#include <slvs/servo/simulate.hpp>

#include <cmath>
#include <memory>

#include <slvs/solvers/cvode.hpp>

namespace slvs::inline servo {
namespace {

// The integrated state and how it moves under an applied screw.
class Plant {
 public:
  virtual ~Plant() = default;
  virtual int dimension() const = 0;
  virtual Evaluation evaluate(const Eigen::VectorXd& x,
                              ImageBorder border = ImageBorder::kHard) const = 0;
  virtual Eigen::VectorXd derivative(const Eigen::VectorXd& x, const Vec6<double>& v) const = 0;
  virtual Eigen::VectorXd step(const Eigen::VectorXd& x, const Vec6<double>& v, double T) const = 0;
  virtual void fill(SimulationSample& sample, const Eigen::VectorXd& x) const = 0;
  virtual bool has_pose() const = 0;
};

class FullPosePlant final : public Plant {
 public:
  explicit FullPosePlant(const ServoSystem& sys) : sys_(sys) {}
  int dimension() const override { return 7; }

  static Eigen::VectorXd state(const Pose<double>& pose) {
    const Eigen::Quaterniond q(pose.R);
    Eigen::VectorXd x(7);
    x << pose.p, q.w(), q.x(), q.y(), q.z();
    return x;
  }
  static Pose<double> pose(const Eigen::VectorXd& x) {
    return {rotation_from_quaternion<double>(x(3), x(4), x(5), x(6)), x.head<3>()};
  }

  Evaluation evaluate(const Eigen::VectorXd& x, ImageBorder border) const override {
    return evaluate_pose(sys_, pose(x), border);
  }

  Eigen::VectorXd derivative(const Eigen::VectorXd& x, const Vec6<double>& v) const override {
    const Pose<double> T = pose(x);
    const double w = x(3);
    const Eigen::Vector3d qv = x.segment<3>(4);
    const Eigen::Vector3d W = v.tail<3>();
    Eigen::VectorXd dx(7);
    dx.head<3>() = T.R * v.head<3>();
    dx(3) = -0.5 * qv.dot(W);
    dx.segment<3>(4) = 0.5 * (w * W + qv.cross(W));
    return dx;
  }

  Eigen::VectorXd step(const Eigen::VectorXd& x, const Vec6<double>& v, double T) const override {
    return state(pose(x) * se3_exp<double>(v * T));
  }

  void fill(SimulationSample& s, const Eigen::VectorXd& x) const override {
    s.pose = pose(x);
    if (sys_.surface_is_plane) s.plane = plane_in_camera(sys_, s.pose);
  }
  bool has_pose() const override { return true; }

 private:
  const ServoSystem& sys_;
};

class PlanarPlant final : public Plant {
 public:
  explicit PlanarPlant(const ServoSystem& sys) : sys_(sys) {}
  int dimension() const override { return 3; }
  static PlaneDepth<double> plane(const Eigen::VectorXd& x) { return {x(0), x(1), x(2)}; }

  Evaluation evaluate(const Eigen::VectorXd& x, ImageBorder border) const override {
    return evaluate_plane(sys_, plane(x), border);
  }

  Eigen::VectorXd derivative(const Eigen::VectorXd& x, const Vec6<double>& v) const override {
    return plane_depth_interaction(plane(x)) * v;
  }

  // The camera moves by M = exp(T v): the plane in the new frame is the old one pulled back by M.
  Eigen::VectorXd step(const Eigen::VectorXd& x, const Vec6<double>& v, double T) const override {
    const PlaneDepth<double> p =
        plane_depth_form(plane_normal_form(plane(x)).pulled_back(se3_exp<double>(v * T)));
    return Eigen::Vector3d(p.alpha, p.beta, p.gamma);
  }

  void fill(SimulationSample& s, const Eigen::VectorXd& x) const override { s.plane = plane(x); }
  bool has_pose() const override { return false; }

 private:
  const ServoSystem& sys_;
};

class Recorder {
 public:
  Recorder(const Plant& plant, bool keep) : plant_(plant), keep_(keep) {}
  // Evaluates at x, stores the sample (always keeps the latest one).
  const SimulationSample& record(double t, const Eigen::VectorXd& x) {
    SimulationSample s;
    s.t = t;
    plant_.fill(s, x);
    s.evaluation = plant_.evaluate(x);
    last_ = s;
    if (keep_) samples_.push_back(std::move(s));
    return last_;
  }
  const SimulationSample& last() const { return last_; }
  std::vector<SimulationSample> take() { return std::move(samples_); }

 private:
  const Plant& plant_;
  bool keep_;
  SimulationSample last_;
  std::vector<SimulationSample> samples_;
};

void finish(SimulationResult& result, const Recorder& rec, bool has_pose, StopReason reason,
            std::string detail, long steps) {
  SimulationSummary& s = result.summary;
  const SimulationSample& last = rec.last();
  s.reason = reason;
  s.detail = std::move(detail);
  s.converged = s.reason == StopReason::kConverged;
  s.t_final = last.t;
  s.steps = steps;
  s.final_error_norm =
      last.evaluation.valid ? last.evaluation.e.norm() : std::numeric_limits<double>::quiet_NaN();
  s.final_tilt_deg = last.evaluation.tilt_deg;
  s.final_depth = last.evaluation.depth;
  if (has_pose) {
    s.final_position = last.pose.p;
    s.final_rotation_deg = Eigen::Vector3d(so3_log<double>(last.pose.R) / kDegToRad);
  }
}

// Why a valid evaluation should stop the loop, or kNone to go on.
StopReason stop_reason(const ServoSystem& sys, const Evaluation& ev) {
  if (!ev.valid) return StopReason::kSpotLost;
  if (!ev.v_applied.allFinite()) return StopReason::kDiverged;
  if (ev.e.norm() < sys.scenario.simulation.tolerance) return StopReason::kConverged;
  if (ev.lhat_conditioning < sys.scenario.controller.singular_threshold)
    return StopReason::kLhatSingular;
  return StopReason::kNone;
}

std::string detail_of(const Evaluation& ev, StopReason reason) {
  if (reason == StopReason::kSpotLost) {
    if (!ev.invalid_reason.empty()) return ev.invalid_reason;
    return "spot " + std::to_string(ev.margin_index + 1) + " reached the validity boundary";
  }
  return "";
}

SimulationResult run_discrete(const ServoSystem& sys, const Plant& plant, Eigen::VectorXd x,
                              bool keep) {
  const SimulationConfig& cfg = sys.scenario.simulation;
  SimulationResult result;
  Recorder rec(plant, keep);
  long k = 0;
  for (;; ++k) {
    const double t = double(k) * cfg.period;
    const SimulationSample& s = rec.record(t, x);
    const StopReason reason = stop_reason(sys, s.evaluation);
    if (reason != StopReason::kNone) {
      finish(result, rec, plant.has_pose(), reason, detail_of(s.evaluation, reason), k);
      break;
    }
    if (t + 0.5 * cfg.period > cfg.t_final || k >= cfg.max_steps) {
      finish(result, rec, plant.has_pose(), StopReason::kTimeLimit, "", k);
      break;
    }
    x = plant.step(x, s.evaluation.v_applied, cfg.period);
  }
  result.samples = rec.take();
  return result;
}

SimulationResult run_continuous(const ServoSystem& sys, const Plant& plant, Eigen::VectorXd x,
                                bool keep) {
  const SimulationConfig& cfg = sys.scenario.simulation;
  const double threshold = sys.scenario.controller.singular_threshold;
  SimulationResult result;
  Recorder rec(plant, keep);
  {
    const SimulationSample& s0 = rec.record(0.0, x);
    const StopReason reason = stop_reason(sys, s0.evaluation);
    if (reason != StopReason::kNone) {
      finish(result, rec, plant.has_pose(), reason, detail_of(s0.evaluation, reason), 0);
      result.samples = rec.take();
      return result;
    }
  }
  // The right-hand side and the events see spots past the image border (ImageBorder::kExtended):
  // a trial step just past it stays defined, and the spot-lost root is located exactly.
  auto rhs = [&](double, const Eigen::VectorXd& state, Eigen::VectorXd& dx) {
    const Evaluation ev = plant.evaluate(state, ImageBorder::kExtended);
    if (!ev.valid || !ev.v_applied.allFinite()) return 1;
    dx = plant.derivative(state, ev.v_applied);
    return dx.allFinite() ? 0 : 1;
  };
  auto roots = [&](double, const Eigen::VectorXd& state, Eigen::VectorXd& g) {
    const Evaluation ev = plant.evaluate(state, ImageBorder::kExtended);
    g(1) = ev.validity_margin;
    if (ev.valid) {
      g(0) = ev.e.norm() - cfg.tolerance;
      g(2) = ev.lhat_conditioning - threshold;
    } else {
      g(0) = g(2) = 1.0;
    }
    return 0;
  };
  solvers::CvodeOptions options;
  options.rtol = cfg.rtol;
  options.atol = cfg.atol;
  options.max_steps = cfg.max_steps;
  options.max_step = cfg.max_step;
  solvers::CvodeIntegrator integrator(plant.dimension(), rhs, options);
  integrator.set_roots(3, roots, {-1, -1, -1});
  integrator.reset(0.0, x);
  double t = 0.0;
  long sample_index = 0;
  for (;;) {
    const double t_next = std::min(cfg.t_final, double(sample_index + 1) * cfg.period);
    const auto r = integrator.advance(t_next, x);
    t = r.t;
    const SimulationSample& s = rec.record(t, x);
    if (r.status == solvers::CvodeIntegrator::Result::Status::kFailure) {
      StopReason reason = stop_reason(sys, s.evaluation);
      if (reason == StopReason::kNone || reason == StopReason::kConverged)
        reason = StopReason::kIntegrationFailure;
      finish(
          result, rec, plant.has_pose(), reason,
          reason == StopReason::kIntegrationFailure ? r.message : detail_of(s.evaluation, reason),
          integrator.steps());
      break;
    }
    if (r.status == solvers::CvodeIntegrator::Result::Status::kRoot) {
      // Priority: losing a spot, then a singular L_hat, then convergence.
      auto fired = [&](int i) {
        return std::find(r.roots.begin(), r.roots.end(), i) != r.roots.end();
      };
      const StopReason reason = fired(1)   ? StopReason::kSpotLost
                                : fired(2) ? StopReason::kLhatSingular
                                           : StopReason::kConverged;
      finish(result, rec, plant.has_pose(), reason, detail_of(s.evaluation, reason),
             integrator.steps());
      break;
    }
    ++sample_index;
    if (t >= cfg.t_final) {
      finish(result, rec, plant.has_pose(), StopReason::kTimeLimit, "", integrator.steps());
      break;
    }
  }
  result.samples = rec.take();
  return result;
}

}  // namespace

SimulationResult simulate(const ServoSystem& sys, const SimulationOptions& options,
                          const std::optional<Pose<double>>& initial) {
  const Pose<double> start = initial.value_or(pose_from_position_rotation_deg<double>(
      sys.scenario.task.initial_position, sys.scenario.task.initial_rotation_deg));
  std::unique_ptr<Plant> plant;
  Eigen::VectorXd x;
  if (options.plant == PlantKind::kPlanar) {
    if (sys.object_task || !sys.surface_is_plane)
      throw ServoError("simulation: the reduced planar model needs laser features on a plane");
    plant = std::make_unique<PlanarPlant>(sys);
    const PlaneDepth<double> p = plane_in_camera(sys, start);
    x = Eigen::Vector3d(p.alpha, p.beta, p.gamma);
  } else {
    plant = std::make_unique<FullPosePlant>(sys);
    x = FullPosePlant::state(start);
  }
  return sys.scenario.simulation.mode == SimulationMode::kDiscrete
             ? run_discrete(sys, *plant, x, options.record_samples)
             : run_continuous(sys, *plant, x, options.record_samples);
}

}  // namespace slvs::inline servo
