// The servo certification problem, its driver and certificate.json (certify_servo.hpp).
#include <slvs/verify/certify_servo.hpp>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <limits>
#include <random>

#include <slvs/analysis/equilibrium.hpp>
#include <slvs/parallel/analysis_error.hpp>
#include <slvs/scenario/scenario_toml.hpp>
#include <slvs/verify/certify_json.hpp>
#include <slvs/verify/counterexample_check.hpp>
#include <slvs/verify/lyapunov.hpp>
#include <slvs/verify/servo_lyapunov_shape.hpp>

namespace slvs::inline verify {
namespace {

using json = nlohmann::ordered_json;

IntervalVector head_intervals(const Box& z, int n) {
  return z.intervals(0, n);
}

// z with its states (the first 3 coordinates) shrunk to their midpoint.
Box with_states_at_midpoint(const Box& z) {
  Box zp = z;
  const Eigen::VectorXd zc = z.mid();
  for (int i = 0; i < 3; ++i) zp.lo(i) = zp.hi(i) = zc(i);
  return zp;
}

}  // namespace

std::vector<ServoParameterRange> parse_servo_parameter_ranges(
    const std::vector<std::string>& texts) {
  if (texts.empty()) throw AnalysisError("--param: at least one KEY=LO:HI is required");
  std::vector<ServoParameterRange> ranges;
  for (const std::string& text : texts) {
    const ParamRange r = parse_param_range(text, "--param", false);
    if (r.count != 0) throw AnalysisError("--param '" + text + "': expected KEY=LO:HI (no :N)");
    const auto key = servo_parameter_from_key(r.key);
    if (!key)
      throw AnalysisError("--param '" + text + "': unknown key '" + r.key +
                          "' (expected one of: " + enum_names<ServoParameter>() + ")");
    ranges.push_back({*key, r.lo, r.hi});
  }
  return ranges;
}

// ---- the problem -----------------------------------------------------------------------------

ServoCertificationProblem::ServoCertificationProblem(const ServoIntervalModel& model, Box params,
                                                     ServoCandidate candidate, double safety)
    : model_(model), params_(std::move(params)), cand_(std::move(candidate)), safety_(safety) {
  P_error_ = Eigen::Matrix3d::Identity();
  if (cand_.kind == CandidateKind::kError) {
    const ServoPoint pt = model_.evaluate(cand_.center, params_.mid(), true);
    const Eigen::MatrixXd Je = pt.jac_e.leftCols(3);
    P_error_ = Je.transpose() * Je;
  }
}

Box ServoCertificationProblem::search_box() const {
  const Eigen::Vector3d& x = cand_.center;
  const double g = std::abs(x(2));
  return Box(Eigen::Vector3d(x(0) - 1.2, x(1) - 1.2, 0.2 * g),
             Eigen::Vector3d(x(0) + 1.2, x(1) + 1.2, 3.0 * g));
}

Box ServoCertificationProblem::level_box(double c) const {
  // Half as wide again as the ellipsoid: boxes touching the root's boundary must be outside,
  // and near the ellipsoid's poles a tight root makes that take many splits.
  if (cand_.kind == CandidateKind::kQuadratic) return ellipsoid_box(cand_.P, cand_.center, c, 1.5);
  // |e|^2 <= c: the linearisation's ellipsoid, widened, and the hull of sampled points.
  Box b = ellipsoid_box(P_error_, cand_.center, c, 1.5);
  const Box S = search_box();
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Eigen::VectorXd pm = params_.mid();
  for (int k = 0; k < 20000; ++k) {
    Eigen::Vector3d x;
    for (int i = 0; i < 3; ++i) x(i) = S.lo(i) + u(rng) * (S.hi(i) - S.lo(i));
    Eigen::VectorXd p = pm;
    for (int j = 0; j < p.size(); ++j)
      p(j) = params_.lo(j) + u(rng) * (params_.hi(j) - params_.lo(j));
    const ServoPoint pt = model_.evaluate(x, p);
    if (!pt.defined || pt.e.squaredNorm() > c) continue;
    for (int i = 0; i < 3; ++i) {
      const double h = 0.15 * (x(i) - cand_.center(i));
      b.lo(i) = std::min(b.lo(i), x(i) + h);
      b.hi(i) = std::max(b.hi(i), x(i) + h);
    }
  }
  return b;
}

Box ServoCertificationProblem::inner_box(double eps) const {
  return ellipsoid_box(cand_.kind == CandidateKind::kQuadratic ? cand_.P : P_error_, cand_.center,
                       eps, cand_.kind == CandidateKind::kQuadratic ? 1.25 : 1.6);
}

ServoBoxOptions ServoCertificationProblem::box_options(bool jacobian) const {
  const bool error = cand_.kind == CandidateKind::kError;
  ServoBoxOptions opt;
  opt.validity_safety = safety_;
  opt.jacobian = jacobian || error;
  opt.candidate = error ? BoxCandidate::kError : BoxCandidate::kQuadratic;
  opt.P = cand_.P;
  opt.center = cand_.center;
  // The local check needs df/dx and the margins only: the slope form of e (which tightens e's
  // value) does not pay for itself there.
  if (jacobian) opt.slope_at_desired = false;
  return opt;
}

const ServoBox& ServoCertificationProblem::evaluate(const Box& z, bool jacobian) {
  const bool error = cand_.kind == CandidateKind::kError;
  const bool jac = jacobian || error;
  if (have_cache_ && cached_jacobian_ == jac && z.lo == cached_box_.lo && z.hi == cached_box_.hi)
    return cached_;
  cached_ = model_.evaluate(head_intervals(z, 3), z.intervals(3, param_dim()), box_options(jac));
  cached_box_ = z;
  cached_jacobian_ = jac;
  have_cache_ = true;
  return cached_;
}

Interval ServoCertificationProblem::lyapunov(const Box& z) {
  if (cand_.kind == CandidateKind::kQuadratic) return quadratic_form(cand_.P, cand_.center, z);
  const ServoBox& b = evaluate(z, false);
  if (!b.defined) return Interval(0.0, std::numeric_limits<double>::infinity());
  return b.V;
}

CertificationProblem::Shell ServoCertificationProblem::shell(const Box& z) {
  const ServoBox& b = evaluate(z, false);
  Shell s;
  s.defined = b.defined;
  s.valid = b.valid;
  s.V = cand_.kind == CandidateKind::kQuadratic
            ? intersect(quadratic_form(cand_.P, cand_.center, z), b.V)
            : b.V;
  s.Vdot = b.Vdot;
  const int D = z.dim();
  // The first-order coefficients are the widths each dimension contributes. The remainder is
  // split between the parameters and the states: the parameters get the remainder that stays
  // when the states shrink to their midpoint (measured, one evaluation, only when the decrease
  // is not proved), shared by their widths relative to the parameter box; the states get the
  // rest, shared by their widths. (Giving the parameters a share by width alone split them high
  // in the tree, which doubles every subtree below: 98k boxes instead of 700 for a level that
  // needs none.)
  s.hint = b.vdot_hint;
  const double w = b.Vdot.upper() - b.Vdot.lower();
  const bool proved = b.defined && b.valid && b.Vdot.upper() + safety_ * w < 0.0;
  if (s.hint.size() == D && b.defined && !proved) {
    const double r = b.vdot_remainder;
    double r_params = 0.0;
    if (param_dim() > 0 && r > 0.0) {
      const Box zp = with_states_at_midpoint(z);
      ServoBoxOptions opt = box_options(false);
      const ServoBox bp = model_.evaluate(head_intervals(zp, 3), zp.intervals(3, param_dim()), opt);
      r_params = bp.defined ? std::min(r, bp.vdot_remainder) : r;
    }
    auto share = [&](int from, int to, double amount) {
      Eigen::VectorXd rel = Eigen::VectorXd::Zero(D);
      for (int k = from; k < to; ++k) {
        rel(k) = relative_width(z, k);
      }
      if (rel.sum() > 0) s.hint += amount * rel / rel.sum();
    };
    share(0, 3, r - r_params);
    share(3, D, r_params);
  }
  if (!b.valid && b.validity_hint.size() == D && b.validity_hint.sum() > 0)
    s.hint = b.validity_hint;
  if (!b.defined) s.hint = undefined_hint(z);
  return s;
}

double ServoCertificationProblem::relative_width(const Box& z, int k) const {
  const double scale = k < 3 ? 1.0 : std::max(1e-300, params_.hi(k - 3) - params_.lo(k - 3));
  return (z.hi(k) - z.lo(k)) / scale;
}

Eigen::VectorXd ServoCertificationProblem::undefined_hint(const Box& z) {
  // Undefined over the box: when it stays undefined with the states at their midpoint, the
  // parameter-only stage (s*, L* and its pseudo-inverse) is the cause: split the parameters
  // (relative to the parameter box); else the states.
  const int D = z.dim(), m = param_dim();
  const Box zp = with_states_at_midpoint(z);
  const bool stage = !model_.evaluate(zp.intervals(0, 3), zp.intervals(3, m)).defined;
  Eigen::VectorXd hint = Eigen::VectorXd::Zero(D);
  for (int k = stage ? 3 : 0; k < (stage ? D : 3); ++k) {
    hint(k) = relative_width(z, k);
  }
  return hint;
}

CertificationProblem::Local ServoCertificationProblem::local(const Box& z) {
  const ServoBox& b = evaluate(z, true);
  Local l;
  l.defined = b.defined;
  l.valid = b.valid;
  if (!b.defined) {
    l.hint = undefined_hint(z);
    return l;
  }
  const IntervalMatrix M = negated_symmetric_part(cand_.P, b.jac_x);
  l.negative_definite = certainly_positive_definite(M, safety_);
  if (!b.valid && b.validity_hint.size() == z.dim()) {
    l.hint = b.validity_hint;
  } else if (!l.negative_definite) {
    // Split where sym(P J) varies most: central differences of the double Jacobian across the
    // box, dimension by dimension (a heuristic; the proof is the interval test above).
    const int D = z.dim(), m = param_dim();
    const Eigen::VectorXd zc = z.mid();
    l.hint = Eigen::VectorXd::Zero(D);
    for (int k = 0; k < D; ++k) {
      Eigen::VectorXd a = zc, c = zc;
      a(k) = z.lo(k), c(k) = z.hi(k);
      const ServoPoint pa = model_.evaluate(a.head<3>(), a.tail(m), true);
      const ServoPoint pc = model_.evaluate(c.head<3>(), c.tail(m), true);
      if (!pa.defined || !pc.defined) {
        l.hint(k) = std::numeric_limits<double>::infinity();
        continue;
      }
      const Eigen::Matrix3d dJ = pc.jac_f.leftCols(3) - pa.jac_f.leftCols(3);
      l.hint(k) = (cand_.P * dJ + dJ.transpose() * cand_.P).norm();
    }
  }
  return l;
}

CertificationProblem::Point ServoCertificationProblem::point(const Eigen::VectorXd& z) {
  Point p;
  const Eigen::Vector3d x = z.head<3>();
  const bool error = cand_.kind == CandidateKind::kError;
  const ServoPoint pt = model_.evaluate(x, z.tail(param_dim()), error);
  p.defined = pt.defined;
  p.margin = pt.margin;
  if (!pt.defined) return p;
  if (!error) {
    const Eigen::Vector3d d = x - cand_.center;
    p.V = d.dot(cand_.P * d);
    p.Vdot = 2.0 * d.dot(cand_.P * pt.f);
  } else {
    p.V = pt.e.squaredNorm();
    p.Vdot = 2.0 * pt.e.dot(pt.jac_e.leftCols(3) * pt.f);
  }
  return p;
}

CertificationProblem::Equilibrium ServoCertificationProblem::equilibrium(const Box& region) {
  Equilibrium e;
  const Box H = region.head(3);
  if (model_.taught()) {
    const Eigen::Vector3d& xd = model_.desired_plane();
    e.box = Box(xd, xd);
    e.method = EquilibriumProof::kByConstruction;
    e.detail = "s* taught: e(x_d; p) = 0, hence dx/dt = 0, for every p";
    e.proved = H.contains(e.box);
    if (!e.proved) e.detail = "the desired plane lies outside the local region";
    return e;
  }
  const Eigen::VectorXd pm = region.tail(param_dim()).mid();
  const ServoPoint pt = model_.evaluate(cand_.center, pm, true);
  const Eigen::MatrixXd J0 = pt.jac_f.leftCols(3);
  auto fb = [&](const IntervalVector& x, const IntervalVector& p) {
    const ServoBox b = model_.evaluate(x, p);
    if (!b.defined) return IntervalVector(IntervalVector::Constant(3, Interval::whole()));
    return b.f;
  };
  auto jb = [&](const IntervalVector& x, const IntervalVector& p) {
    ServoBoxOptions o;
    o.jacobian = true;
    const ServoBox b = model_.evaluate(x, p, o);
    if (!b.defined) return IntervalMatrix(IntervalMatrix::Constant(3, 3, Interval::whole()));
    return b.jac_x;
  };
  for (double r = 1e-12; r < 1e-2; r *= 4) {
    const Eigen::Vector3d h = Eigen::Vector3d::Constant(r) + r * cand_.center.cwiseAbs();
    const Box X(cand_.center - h, cand_.center + h);
    if (!H.contains(X)) break;
    if (krawczyk(fb, jb, J0, X, region.tail(param_dim()))) {
      e.proved = true;
      e.method = EquilibriumProof::kKrawczyk;
      e.box = X;
      e.detail = "a unique zero of dx/dt in the box for every p (Krawczyk)";
      return e;
    }
  }
  e.detail = "Krawczyk's test failed around the equilibrium";
  return e;
}

// ---- driver -----------------------------------------------------------------------------------

ServoCertificate certify_servo(const Scenario& scenario,
                               const std::vector<ServoParameterRange>& parameters,
                               const ServoCertifyOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<ServoParameter> keys;
  for (const auto& r : parameters) {
    if (!(r.lower <= r.upper) || !std::isfinite(r.lower) || !std::isfinite(r.upper))
      throw ServoError(std::string(servo_parameter_key(r.parameter)) +
                       ": the range must be finite with lower <= upper");
    keys.push_back(r.parameter);
  }
  const ServoIntervalModel model(scenario, keys);
  const int m = int(keys.size());
  Eigen::VectorXd lo(m), hi(m);
  for (int j = 0; j < m; ++j) lo(j) = parameters[j].lower, hi(j) = parameters[j].upper;
  const Box pbox(lo, hi);
  const Eigen::VectorXd pc = pbox.mid();
  // Each range must keep the scenario valid (e.g. fx_scale > 0).
  for (int j = 0; j < m; ++j) {
    Eigen::VectorXd p = pc;
    p(j) = lo(j);
    (void)model.scenario_with(p);
    p(j) = hi(j);
    (void)model.scenario_with(p);
  }

  ServoCertificate cert;
  cert.scenario_toml = scenario_to_toml(model.system().scenario);
  cert.parameters = parameters;

  // The equilibrium at the centre of the box and its linearisation.
  Eigen::Vector3d xs = model.desired_plane();
  if (!model.taught()) {
    const ServoSystem sys_c = build_servo_system(model.scenario_with(pc));
    const EquilibriumResult eq = find_equilibrium(sys_c);
    if (eq.found) xs = Eigen::Vector3d(eq.plane.alpha, eq.plane.beta, eq.plane.gamma);
    for (int it = 0; it < 20; ++it) {  // polish on the certified formulas
      const ServoPoint pt = model.evaluate(xs, pc, true);
      const Eigen::Vector3d step = pt.jac_f.leftCols(3).fullPivLu().solve(-pt.f);
      xs += step;
      if (step.norm() < 1e-15 * std::max(1.0, xs.norm())) break;
    }
    const ServoPoint pt = model.evaluate(xs, pc);
    if (!pt.defined || pt.f.norm() > 1e-10)
      throw ServoError("task.desired: no equilibrium found for s* from the model");
    if (options.kind == CandidateKind::kError && pt.e.norm() > 1e-9)
      throw ServoError(
          "task.features: the error candidate needs e = 0 at the equilibrium, but |e| = " +
          std::to_string(pt.e.norm()) + " there (a stalled equilibrium); use the quadratic one");
  }
  const ServoPoint lin = model.evaluate(xs, pc, true);
  cert.linearisation = lin.jac_f.leftCols(3);
  ServoCandidate cand;
  cand.kind = options.kind;
  cand.center = xs;
  try {
    cand.P = solve_lyapunov(cert.linearisation, Eigen::Matrix3d::Identity());
  } catch (const std::invalid_argument& e) {
    throw ServoError(std::string("controller: ") + e.what() + " at the equilibrium");
  }

  // Linearisations over the parameter box (corners, centre, and seeded random points): the
  // Lyapunov P of the centre is kept when it is a common Lyapunov function of all of them with
  // some margin; else P is made robust (lyapunov.hpp, robust_lyapunov).
  std::vector<Eigen::MatrixXd> As{cert.linearisation};
  {
    std::mt19937_64 rng(options.certify.seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const int corners = m <= 6 ? (1 << m) : 64;
    for (int k = 0; k < corners + 16; ++k) {
      Eigen::VectorXd p(m);
      for (int j = 0; j < m; ++j)
        p(j) = k < corners ? ((k >> j & 1) ? hi(j) : lo(j)) : lo(j) + u(rng) * (hi(j) - lo(j));
      const ServoPoint pt = model.evaluate(xs, p, true);
      if (pt.defined) As.push_back(pt.jac_f.leftCols(3));
    }
  }
  const double rate_lyapunov = decay_rate(cand.P, As);
  cert.P_method = "lyapunov";
  const double wanted =
      -0.1 *
      std::abs(
          Eigen::EigenSolver<Eigen::Matrix3d>(cert.linearisation).eigenvalues().real().maxCoeff());
  const bool robust = options.p_choice == PChoice::kRobust ||
                      (options.p_choice == PChoice::kAuto && !(rate_lyapunov < wanted));
  if (robust) {
    const Eigen::MatrixXd Pr = robust_lyapunov(cand.P, As, 6000, options.certify.seed);
    if (decay_rate(Pr, As) < rate_lyapunov) {
      cand.P = Pr;
      cert.P_method = "robust_lyapunov";
    }
  }
  if (options.p_choice == PChoice::kSdp) {
    cand.P = servo_sdp_P(As).P;
    cert.P_method = "sdp_common_decay";
  } else if (options.p_choice == PChoice::kShape) {
    ServoCertificationProblem probe(model, pbox, cand, options.certify.safety);
    ServoShapeOptions so;
    so.seed = options.certify.seed;
    const ServoShapeResult r = servo_shape_P(model, pbox, As, probe.search_box(), so);
    cand.P = r.P;
    cert.P_method = "sdp_shape";
    if (options.certify.progress) options.certify.progress("candidate: " + r.detail);
  }
  cert.decay_rate = decay_rate(cand.P, As);

  if (options.improve && cand.kind == CandidateKind::kQuadratic) {
    // Sample f once over the search box and the parameter box.
    ServoCertificationProblem probe(model, pbox, cand, options.certify.safety);
    const Box S = probe.search_box();
    std::mt19937_64 rng(options.certify.seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<LyapunovSample> samples;
    for (int k = 0; k < 40000; ++k) {
      LyapunovSample s;
      s.x = Eigen::Vector3d(S.lo(0) + u(rng) * (S.hi(0) - S.lo(0)),
                            S.lo(1) + u(rng) * (S.hi(1) - S.lo(1)),
                            S.lo(2) + u(rng) * (S.hi(2) - S.lo(2)));
      Eigen::VectorXd p(m);
      for (int j = 0; j < m; ++j) p(j) = lo(j) + u(rng) * (hi(j) - lo(j));
      const ServoPoint pt = model.evaluate(s.x, p);
      s.valid = pt.defined && pt.margin > 0;
      s.f = pt.defined ? Eigen::VectorXd(pt.f) : Eigen::VectorXd::Zero(3);
      samples.push_back(std::move(s));
    }
    ImproveOptions io;
    io.seed = options.certify.seed;
    io.rate_bound = std::min(wanted, 0.5 * cert.decay_rate);
    const ImproveResult ir = improve_quadratic(cand.P, xs, samples, As, io);
    if (ir.volume_gain > 1.0) {
      cand.P = ir.P;
      cert.improve_gain = ir.volume_gain;
      cert.P_method += "+improved";
      cert.decay_rate = decay_rate(cand.P, As);
    }
  }
  cert.candidate = cand;

  ServoCertificationProblem problem(model, pbox, cand, options.certify.safety);
  cert.result = certify(problem, options.certify);
  cert.parameter_boxes = model.cache_misses();
  for (const Counterexample& c : cert.result.counterexamples) {
    const CounterexampleCheck check = check_counterexample_full_pose(model, cand, c);
    if (check.confirmed && !(check.V >= cert.confirmed_bound)) cert.confirmed_bound = check.V;
    cert.counterexample_checks.push_back(check);
  }
  cert.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return cert;
}

// ---- certificate.json --------------------------------------------------------------------------

namespace {

using certificate_parts::mat;
using certificate_parts::vec;

json lasers_json(const LaserSensor<double>& s) {
  json a = json::array();
  for (const auto& l : s) a.push_back({{"origin", vec(l.origin)}, {"direction", vec(l.direction)}});
  return a;
}

}  // namespace

std::string certificate_claim(const ServoCertificate& cert) {
  std::string p;
  for (const auto& r : cert.parameters) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "%s%s in [%.17g, %.17g]", p.empty() ? "" : ", ",
                  servo_parameter_key(r.parameter), r.lower, r.upper);
    p += buf;
  }
  char buf[600];
  std::snprintf(buf, sizeof buf,
                "For every parameter (%s), every start x = (alpha, beta, gamma) of the root box "
                "with V(x) <= %.17g converges to the equilibrium under the reduced planar closed "
                "loop, every spot staying visible; V is the %s candidate.",
                p.empty() ? "none: the scenario's values" : p.c_str(), cert.result.level,
                to_string(cert.candidate.kind));
  return buf;
}

std::string certificate_json(const ServoCertificate& cert) {
  const Scenario scenario = parse_scenario(cert.scenario_toml);
  std::vector<ServoParameter> keys;
  for (const auto& r : cert.parameters) keys.push_back(r.parameter);
  const ServoIntervalModel model(scenario, keys);
  const ServoSystem& sys = model.system();
  const CertifyResult& r = cert.result;

  json system;
  system["kind"] = "servo_planar";
  system["camera"] = {{"fx", sys.model_camera.fx},       {"fy", sys.model_camera.fy},
                      {"u0", sys.model_camera.u0},       {"v0", sys.model_camera.v0},
                      {"width", sys.model_camera.width}, {"height", sys.model_camera.height}};
  system["true_lasers"] = lasers_json(sys.true_sensor);
  system["model_lasers"] = lasers_json(sys.model_sensor);
  system["hand_eye"] = mat(sys.hand_eye);
  system["feature_set"] = feature_set_name(sys.features);
  system["interaction"] = to_string(scenario.controller.interaction);
  system["dof"] = to_string(scenario.controller.dof);
  system["desired"] = to_string(scenario.task.desired);
  system["desired_plane"] = vec(model.desired_plane());
  system["nominal_parameters"] = {
      {"errors.fx_scale", scenario.errors.fx_scale},
      {"errors.fy_scale", scenario.errors.fy_scale},
      {"errors.u0_offset", scenario.errors.u0_offset},
      {"errors.v0_offset", scenario.errors.v0_offset},
      {"controller.gain", scenario.controller.gain_at_zero > 0 ? scenario.controller.gain_at_zero
                                                               : scenario.controller.gain}};
  system["s_star"] = vec(sys.s_star);
  system["L_star"] = mat(sys.L_star);

  json params = json::array();
  for (const auto& p : cert.parameters)
    params.push_back(
        {{"key", servo_parameter_key(p.parameter)}, {"lower", p.lower}, {"upper", p.upper}});

  json out;
  certificate_parts::put_head(out, r);
  out["claim"] = certificate_claim(cert);
  out["scenario_toml"] = cert.scenario_toml;
  out["parameters"] = params;
  out["system"] = system;
  out["candidate"] = {{"kind", to_string(cert.candidate.kind)},
                      {"P", mat(cert.candidate.P)},
                      {"center", vec(cert.candidate.center)},
                      {"local_P", mat(cert.candidate.P)},
                      {"linearisation", mat(cert.linearisation)},
                      {"P_method", cert.P_method},
                      {"decay_rate", cert.decay_rate},
                      {"improve_volume_gain", cert.improve_gain}};
  certificate_parts::put_result(out, r);
  for (std::size_t k = 0; k < cert.counterexample_checks.size(); ++k) {
    const CounterexampleCheck& c = cert.counterexample_checks[k];
    out["counterexamples"][k]["full_pose"] = {
        {"confirmed", c.confirmed},
        {"V", std::isfinite(c.V) ? json(c.V) : json(nullptr)},
        {"Vdot", std::isfinite(c.Vdot) ? json(c.Vdot) : json(nullptr)},
        {"detail", c.detail}};
  }
  out["falsification_bound_confirmed"] =
      std::isfinite(cert.confirmed_bound) ? json(cert.confirmed_bound) : json(nullptr);
  return out.dump(1) + "\n";
}

}  // namespace slvs::inline verify
