// Branch-free planar closed loop over boxes (interval_servo.hpp). Compiled with -frounding-math.
//
// One template, evaluate_loop<T>, computes dx/dt, e and the validity margins for
//   T = double                                   (falsification, tests against the simulator),
//   T = AutoDiffScalar<Matrix<double, 8, 1>>     (double Jacobians: the linearisation),
//   T = FastInterval                             (natural enclosures),
//   T = TaylorModel<8>                           (first-order Taylor models over a box of (x, p)),
//   T = AutoDiffScalar<Matrix<TaylorModel<8>, 3>> (the same with d/dx: Jacobians over the box),
//   T = TaylorModel2<5>                          (second-order models in p: the p-only stage,
//                                                 converted to TaylorModel<8> for the rest).
// Symbols and derivative slots: 0..2 the state, 3..3+m-1 the parameters.
#include <slvs/model/enum_names.hpp>
#include <slvs/verify/interval_servo.hpp>

#include <unsupported/Eigen/AutoDiff>

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <type_traits>

#include <slvs/scenario/scenario_toml.hpp>
#include <slvs/verify/interval_fast.hpp>
#include <slvs/verify/interval_taylor.hpp>
#include <slvs/verify/interval_taylor2.hpp>

#include <slvs/verify/interval_servo_loop.hpp>
#include <slvs/verify/interval_servo_models.hpp>

namespace slvs::inline verify {

using FI = FastInterval;
using servo_loop::kMaxDim;
using TM = TaylorModel<kMaxDim>;
using ADT = Eigen::AutoDiffScalar<Eigen::Matrix<TM, 3, 1>>;
using TM2 = TaylorModel2<servo_loop::kSlots>;  // the parameter-only stage, symbols 0..m-1
using servo_loop::D8;

// Scalar helpers of FastInterval and Taylor models (found by argument-dependent lookup from
// interval_servo_loop.hpp).

[[maybe_unused]] static void mark_undefined_for(const FI&) {
  interval_mark_undefined("singular midpoint matrix");
}
[[maybe_unused]] static void mark_undefined_for(const TM&) {
  interval_mark_undefined("singular midpoint matrix");
}
[[maybe_unused]] static void mark_undefined_for(const TM2&) {
  interval_mark_undefined("singular midpoint matrix");
}
[[maybe_unused]] static double mid_of(const TM2& v) {
  return v.c.mid();
}
[[maybe_unused]] static TM2 sq(const TM2& v) {
  return square(v);
}
[[maybe_unused]] static double mid_of(const FI& v) {
  return v.mid();
}
[[maybe_unused]] static double mid_of(const TM& v) {
  return v.c.mid();
}

[[maybe_unused]] static FI sq(const FI& v) {
  return square(v);
}
[[maybe_unused]] static TM sq(const TM& v) {
  return square(v);
}

// atan(y) for |y| <= 1/8 after k halvings atan(x) = 2 atan(x / (1 + sqrt(1 + x^2))); the
// alternating series sum_{n<=N} (-1)^n y^(2n+1) / (2n+1) has remainder <= |y|^(2N+3) / (2N+3).
[[maybe_unused]] static FI atan_point(double x) {
  FI y(x);
  int k = 0;
  while (y.mag() > 0.125 && k < 12) {
    y = y / (FI(1.0) + sqrt(FI(1.0) + square(y)));
    ++k;
  }
  const int N = 10;
  const FI y2 = square(y);
  FI term = y, sum = y;
  for (int n = 1; n <= N; ++n) {
    term = term * y2;
    const FI t = term / FI(double(2 * n + 1));
    sum = (n % 2 == 1) ? sum - t : sum + t;
  }
  FI r(y.mag());
  FI rp(1.0);
  for (int i = 0; i < 2 * N + 3; ++i) rp = rp * r;
  const double bound = (rp / FI(double(2 * N + 3))).upper();
  sum = sum + FI(-bound, bound);
  return sum * FI(std::ldexp(1.0, k));
}

[[maybe_unused]] static FI atan_fi(const FI& x) {
  if (x.lower() == x.upper()) return atan_point(x.lower());
  return FI(atan_point(x.lower()).lower(), atan_point(x.upper()).upper());
}

[[maybe_unused]] static FI atan_t(const FI& x) {
  return atan_fi(x);
}
[[maybe_unused]] static TM atan_t(const TM& x) {
  return TM::atan_with(x, atan_fi(x.c));
}
[[maybe_unused]] static TM2 atan_t(const TM2& x) {
  return TM2::atan_with(x, atan_fi(x.c));
}

namespace {

using namespace servo_loop;

double nominal_slot(const Scenario& s, int slot) {
  switch (slot) {
    case 0:
      return s.errors.fx_scale;
    case 1:
      return s.errors.fy_scale;
    case 2:
      return s.errors.u0_offset;
    case 3:
      return s.errors.v0_offset;
    default:
      return gain_schedule(s.controller).at_zero();
  }
}

}  // namespace

// ---- public ---------------------------------------------------------------------------------

// The full key, or its part after the table name ("fx_scale").
std::optional<ServoParameter> servo_parameter_from_key(std::string_view key) {
  const auto keys = names_of(ServoParameter{});
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const std::string_view full(keys[i]);
    if (key == full || key == full.substr(full.find('.') + 1)) return ServoParameter(i);
  }
  return std::nullopt;
}

Interval rigorous_atan(const Interval& x) {
  RoundingGuard guard;
  return atan_fi(FI(x)).to_interval();
}

struct ServoIntervalModel::Impl {
  ServoSystem sys;
  std::vector<ServoParameter> params;
  std::vector<int> slot_of;  // parameter index -> slot
  Eigen::VectorXd nominal_slots = Eigen::VectorXd::Zero(kSlots);
  Constants c;

  // Stage A over parameter boxes as Taylor models in the parameter symbols (3..).
  struct StageEntry {
    StageA<TM> tm;
    bool defined = false;
  };
  mutable std::map<std::vector<double>, std::shared_ptr<const StageEntry>> cache;
  mutable long hits = 0, misses = 0;  // misses: boxes computed and inserted
  mutable std::mutex mutex;           // guards the cache, its counters and last_stage
  int stage_order = 2;                // Taylor-model order of stage A
  int stage_subdivisions = 2;         // per parameter, for the remainder of the second-order stage
  // Double evaluation: stage A at the last p.
  mutable Eigen::VectorXd last_p;
  mutable std::shared_ptr<StageA<double>> last_stage;

  int m() const { return int(params.size()); }

  template <class T>
  LoopParams<T> loop_params(const std::vector<T>& p) const {
    std::vector<T> s(kSlots);
    for (int i = 0; i < kSlots; ++i) s[i] = T(nominal_slots(i));
    for (int j = 0; j < m(); ++j) s[slot_of[j]] = p[j];
    return {s[0], s[1], s[2], s[3], s[4]};
  }

  // Inside a RoundingGuard. Stage A over P (interval_servo_models.hpp: second-order models on
  // stage_subdivisions^m sub-boxes for the remainder of a first-order model).
  StageA<TM> subdivided_stage(const std::vector<FI>& P) const {
    const auto params = [this](const auto& p) { return loop_params(p); };
    return servo_loop::subdivided_stage<TM, TM2>(c, params, P, stage_subdivisions);
  }

  // Inside a RoundingGuard. Stage A over a parameter box P as Taylor models in the parameter
  // symbols (cached per box). Where L* varies too much over P for first-order models (a pivot
  // of the solve may vanish), the evaluation is undefined and the branch and bound splits P.
  std::shared_ptr<const StageEntry> stage(const std::vector<FI>& P) const {
    std::vector<double> key;
    for (const FI& v : P) key.push_back(v.lower()), key.push_back(v.upper());
    {
      std::lock_guard<std::mutex> lock(mutex);
      auto it = cache.find(key);
      if (it != cache.end()) {
        ++hits;
        return it->second;
      }
    }
    auto entry = std::make_shared<StageEntry>();
    const bool saved = interval_detail::undefined_flag;
    clear_interval_undefined();
    if (stage_order == 2) {
      entry->tm = subdivided_stage(P);
    } else {
      std::vector<TM> symbols;
      for (int j = 0; j < m(); ++j) symbols.push_back(TM::variable(P[j], 3 + j));
      entry->tm = stage_a<TM>(c, loop_params<TM>(symbols));
    }
    entry->defined = !interval_undefined();
    interval_detail::undefined_flag = saved;
    // Another thread may have computed the same box meanwhile: the values are the same.
    std::lock_guard<std::mutex> lock(mutex);
    if (cache.size() > 50000) cache.clear();
    const auto [it, inserted] = cache.emplace(std::move(key), entry);
    if (inserted) ++misses;
    return it->second;
  }
};

const TM& tm_of(const TM& v) {
  return v;
}
const TM& tm_of(const ADT& v) {
  return v.value();
}

ServoIntervalModel::ServoIntervalModel(const Scenario& scenario,
                                       std::vector<ServoParameter> parameters)
    : impl_(std::make_unique<Impl>()) {
  Impl& im = *impl_;
  const CameraConfig& cam = scenario.camera;
  if (cam.k1 != 0.0 || cam.k2 != 0.0)
    throw ServoError(std::string(cam.k1 != 0.0 ? "camera.k1" : "camera.k2") +
                     ": certification needs an undistorted camera (k1 = k2 = 0)");
  const ControllerConfig& ctl = scenario.controller;
  if (ctl.gain_at_zero != 0.0)
    throw ServoError(
        "controller.gain_at_zero: an adaptive gain (an exponential) is not supported by the "
        "certifier; set gain_at_zero = 0");
  if (scenario.simulation.mode != SimulationMode::kContinuous)
    throw ServoError(
        "simulation.mode: certification is about the continuous loop; discrete time is not "
        "supported");
  if (ctl.max_linear_speed > 0)
    throw ServoError(
        "controller.max_linear_speed: speed saturation is not supported by the certifier");
  if (ctl.max_angular_speed > 0)
    throw ServoError(
        "controller.max_angular_speed: speed saturation is not supported by the certifier");
  if (scenario.task.features == FeatureSetKind::kObjectPoints)
    throw ServoError("task.features: certification needs laser features (not object_points)");
  if (scenario.surface.type != SurfaceType::kPlane)
    throw ServoError("surface.type: certification needs a plane (the reduced planar model)");
  for (std::size_t i = 0; i < parameters.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j)
      if (parameters[i] == parameters[j])
        throw ServoError(std::string(servo_parameter_key(parameters[i])) +
                         ": parameter given twice");
    if (parameters[i] == ServoParameter::kGain && ctl.gain_at_zero > 0)
      throw ServoError("controller.gain: cannot be a parameter with gain_at_zero > 0");
  }
  im.sys = build_servo_system(scenario);
  im.params = std::move(parameters);
  for (ServoParameter p : im.params) im.slot_of.push_back(int(p));
  for (int i = 0; i < kSlots; ++i) im.nominal_slots(i) = nominal_slot(scenario, i);

  im.c = loop_constants(im.sys, ctl.interaction, scenario.task.desired == DesiredSource::kTaught);
  // With every DOF controlled and more than 3 features, applied_screw's normal equations are
  // singular on a plane (L has rank 3), where the controller uses the minimum-norm pseudo-inverse
  // (tests/test_loop_formulas.cpp, DISABLED_PointsWithAllDof).
  if (!im.c.plane_dof && im.c.n_e > 3)
    throw ServoError(
        "controller.dof: \"all\" with more than 3 features is not supported by the certifier "
        "(the reduced loop's least-squares solve is singular on a plane)");
}

ServoIntervalModel::~ServoIntervalModel() = default;

const ServoSystem& ServoIntervalModel::system() const {
  return impl_->sys;
}
const std::vector<ServoParameter>& ServoIntervalModel::parameters() const {
  return impl_->params;
}
int ServoIntervalModel::parameter_count() const {
  return impl_->m();
}
int ServoIntervalModel::feature_dimension() const {
  return impl_->c.n_e;
}
bool ServoIntervalModel::taught() const {
  return impl_->c.taught;
}
const Eigen::Vector3d& ServoIntervalModel::desired_plane() const {
  return impl_->c.x_desired;
}
long ServoIntervalModel::cache_hits() const {
  return impl_->hits;
}
void ServoIntervalModel::set_stage_order(int order, int subdivisions) {
  if (order != 1 && order != 2)
    throw std::invalid_argument("ServoIntervalModel::set_stage_order: order must be 1 or 2");
  if (subdivisions < 1 || subdivisions > 8)
    throw std::invalid_argument("ServoIntervalModel::set_stage_order: subdivisions in 1..8");
  impl_->stage_order = order;
  impl_->stage_subdivisions = subdivisions;
  const std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->cache.clear();
}

ServoStageBox ServoIntervalModel::evaluate_stage(const IntervalVector& P) const {
  const Impl& im = *impl_;
  if (P.size() != im.m())
    throw std::invalid_argument("ServoIntervalModel::evaluate_stage: box of the wrong dimension");
  RoundingGuard guard;
  std::vector<FI> Pf;
  for (int j = 0; j < im.m(); ++j) Pf.push_back(FI(P(j)));
  const std::shared_ptr<const Impl::StageEntry> entry = im.stage(Pf);
  const StageA<TM>& A = entry->tm;
  auto to_interval = [](const TM& v) { return v.range().to_interval(); };
  ServoStageBox out;
  out.defined = entry->defined;
  out.s_star = A.s_star.unaryExpr(to_interval);
  out.L_star = A.L_star.unaryExpr(to_interval);
  out.G = A.G.unaryExpr(to_interval);
  return out;
}

long ServoIntervalModel::cache_misses() const {
  return impl_->misses;
}

Eigen::VectorXd ServoIntervalModel::nominal_parameters() const {
  Eigen::VectorXd p(impl_->m());
  for (int j = 0; j < impl_->m(); ++j) p(j) = impl_->nominal_slots(impl_->slot_of[j]);
  return p;
}

Scenario ServoIntervalModel::scenario_with(const Eigen::VectorXd& p) const {
  Scenario s = impl_->sys.scenario;
  for (int j = 0; j < impl_->m(); ++j)
    s = ScenarioKey(servo_parameter_key(impl_->params[j])).with(s, p(j));
  return s;
}

ServoPoint ServoIntervalModel::evaluate(const Eigen::Vector3d& x, const Eigen::VectorXd& p,
                                        bool jacobians) const {
  const Impl& im = *impl_;
  const int m = im.m(), n = 3 + m;
  ServoPoint out;
  double margin = std::numeric_limits<double>::infinity();
  if (!jacobians) {
    std::shared_ptr<const StageA<double>> stage;
    {
      std::lock_guard<std::mutex> lock(im.mutex);
      if (!im.last_stage || im.last_p.size() != p.size() || im.last_p != p) {
        std::vector<double> pv(p.data(), p.data() + m);
        im.last_stage = std::make_shared<StageA<double>>(stage_a<double>(im.c, im.loop_params(pv)));
        im.last_p = p;
      }
      stage = im.last_stage;
    }
    std::vector<double> pv(p.data(), p.data() + m);
    LoopValue<double> v;
    evaluate_loop<double>(im.c, x, im.loop_params(pv), *stage, nullptr, v);
    out.f = v.f;
    out.e = v.e;
    for (std::size_t i = 0; i < v.margins.value.size(); ++i)
      margin = std::min(margin, v.margins.value[i] * v.margins.scale[i]);
    for (std::size_t i = 0; i < stage->margins.value.size(); ++i)
      margin = std::min(margin, stage->margins.value[i] * stage->margins.scale[i]);
  } else {
    std::vector<D8> pd;
    for (int j = 0; j < m; ++j) pd.push_back(D8(p(j), kMaxDim, 3 + j));
    const LoopParams<D8> lp = im.loop_params(pd);
    const StageA<D8> A = stage_a<D8>(im.c, lp);
    Vec3<D8> xd;
    for (int i = 0; i < 3; ++i) xd(i) = D8(x(i), kMaxDim, i);
    LoopValue<D8> v;
    evaluate_loop<D8>(im.c, xd, lp, A, nullptr, v);
    out.jac_f.resize(3, n);
    out.jac_e.resize(v.e.size(), n);
    for (int i = 0; i < 3; ++i) {
      out.f(i) = v.f(i).value();
      out.jac_f.row(i) = v.f(i).derivatives().head(n).transpose();
    }
    out.e.resize(v.e.size());
    for (int i = 0; i < v.e.size(); ++i) {
      out.e(i) = v.e(i).value();
      out.jac_e.row(i) = v.e(i).derivatives().head(n).transpose();
    }
    for (std::size_t i = 0; i < v.margins.value.size(); ++i)
      margin = std::min(margin, v.margins.value[i].value() * v.margins.scale[i]);
    for (std::size_t i = 0; i < A.margins.value.size(); ++i)
      margin = std::min(margin, A.margins.value[i].value() * A.margins.scale[i]);
  }
  out.margin = margin;
  out.defined = out.f.allFinite() && out.e.allFinite() && std::isfinite(margin);
  if (!out.defined) out.margin = std::min(out.margin, -1.0);
  return out;
}

ServoBox ServoIntervalModel::evaluate(const IntervalVector& X, const IntervalVector& P,
                                      const ServoBoxOptions& options) const {
  const Impl& im = *impl_;
  const int m = im.m(), n = 3 + m, ne = im.c.n_e;
  if (X.size() != 3 || P.size() != m)
    throw std::invalid_argument("ServoIntervalModel::evaluate: box of the wrong dimension");
  const bool jac = options.jacobian || options.candidate == BoxCandidate::kError;
  ServoBox out;

  RoundingGuard guard;
  const bool saved_flag = interval_detail::undefined_flag;
  std::vector<FI> Pf;
  for (int j = 0; j < m; ++j) Pf.push_back(FI(P(j)));
  const std::shared_ptr<const Impl::StageEntry> SA_ptr = im.stage(Pf);
  const Impl::StageEntry& SA = *SA_ptr;
  bool defined = SA.defined;

  // Symbols of the box.
  Vec3<TM> xt;
  for (int i = 0; i < 3; ++i) xt(i) = TM::variable(FI(X(i)), i);
  std::vector<TM> pt;
  for (int j = 0; j < m; ++j) pt.push_back(TM::variable(Pf[j], 3 + j));

  // Slope of e in x over hull(X, x_d) (taught: e(x_d; p) = 0 for every p):
  // e_i(x; p) = sum_k d_k e_i(xi; p) (x_k - x_d,k), xi on the segment [x_d, x], the same p.
  // Each coefficient is a Taylor model over hull(X, x_d) x P: its state terms (symbols of the
  // hull, not of X) go into the remainder, its parameter terms stay (the same symbols as the
  // box's), so that e keeps its first-order dependence on p (which G(p) e needs: the sign of
  // the alpha-gamma coupling follows the principal-point offset).
  std::vector<TM> e_slope;
  if (options.slope_at_desired && im.c.taught) {
    clear_interval_undefined();
    Vec3<ADT> xh;
    for (int i = 0; i < 3; ++i) {
      const FI hull_i = hull(FI(X(i)), FI(im.c.x_desired(i)));
      xh(i) = ADT(TM::variable(hull_i, i), 3, i);
    }
    std::vector<ADT> pa;
    for (int j = 0; j < m; ++j) pa.push_back(ADT(pt[j]));
    const LoopParams<ADT> lp = im.loop_params(pa);
    const ImagePoints<ADT> meas = measure<ADT>(im.c, xh, lp, nullptr);
    const VecX<ADT> sv = feature_values<ADT>(im.c, meas, ADT(SA.tm.a_star));
    if (!interval_undefined()) e_slope = slope_form_at_desired(im.c, sv, xt);
  }
  auto choose = [&](TM& e, int i) {
    if (e_slope.empty()) return;
    const FI a = e.range(), b = e_slope[i].range();
    if (b.upper() - b.lower() < a.upper() - a.lower()) e = e_slope[i];
  };

  // The box.
  clear_interval_undefined();
  std::vector<TM> f(3), e(ne);
  std::vector<std::array<TM, 3>> Jf(3), Je(ne);
  std::vector<TM> margins;
  if (!jac) {
    const Tightener<TM> tighten = [&](VecX<TM>& ev) {
      for (int i = 0; i < ev.size(); ++i) choose(ev(i), i);
    };
    LoopValue<TM> v;
    evaluate_loop<TM>(im.c, xt, im.loop_params(pt), SA.tm, &tighten, v);
    for (int i = 0; i < 3; ++i) f[i] = v.f(i);
    for (int i = 0; i < ne; ++i) e[i] = v.e(i);
    margins = v.margins.value;
  } else {
    Vec3<ADT> xa;
    for (int i = 0; i < 3; ++i) xa(i) = ADT(xt(i), 3, i);
    std::vector<ADT> pa;
    for (int j = 0; j < m; ++j) pa.push_back(ADT(pt[j]));
    const Tightener<ADT> tighten = [&](VecX<ADT>& ev) {
      for (int i = 0; i < ev.size(); ++i) choose(ev(i).value(), i);
    };
    LoopValue<ADT> v;
    evaluate_loop<ADT>(im.c, xa, im.loop_params(pa), lift_stage<ADT>(SA.tm), &tighten, v);
    for (int i = 0; i < 3; ++i) {
      f[i] = v.f(i).value();
      for (int k = 0; k < 3; ++k) Jf[i][k] = v.f(i).derivatives()(k);
    }
    for (int i = 0; i < ne; ++i) {
      e[i] = v.e(i).value();
      for (int k = 0; k < 3; ++k) Je[i][k] = v.e(i).derivatives()(k);
    }
    for (const ADT& mg : v.margins.value) margins.push_back(mg.value());
  }
  defined = defined && !interval_undefined();

  out.f.resize(3);
  for (int i = 0; i < 3; ++i) out.f(i) = f[i].range().to_interval();
  out.e.resize(ne);
  for (int i = 0; i < ne; ++i) out.e(i) = e[i].range().to_interval();
  if (jac) {
    out.jac_x.resize(3, 3);
    out.jac_e_x.resize(ne, 3);
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 3; ++k) out.jac_x(i, k) = Jf[i][k].range().to_interval();
    for (int i = 0; i < ne; ++i)
      for (int k = 0; k < 3; ++k) out.jac_e_x(i, k) = Je[i][k].range().to_interval();
  }

  // The candidate's V and dV/dt as Taylor models.
  out.vdot_hint = Eigen::VectorXd::Zero(n);
  if (options.candidate != BoxCandidate::kNone) {
    TM V(0.0), Vdot(0.0);
    if (options.candidate == BoxCandidate::kQuadratic) {
      const Eigen::Matrix3d& Pm = options.P;
      Vec3<TM> d, Pd;
      for (int i = 0; i < 3; ++i) d(i) = xt(i) - TM(options.center(i));
      for (int i = 0; i < 3; ++i) {
        Pd(i) = TM(0.0);
        for (int j = 0; j < 3; ++j) Pd(i) += d(j) * Pm(i, j);
      }
      for (int i = 0; i < 3; ++i) {
        V += d(i) * Pd(i);
        Vdot += TM(2.0) * Pd(i) * f[i];
      }
    } else {
      for (int i = 0; i < ne; ++i) {
        V += square(e[i]);
        TM de(0.0);
        for (int j = 0; j < 3; ++j) de += Je[i][j] * f[j];
        Vdot += TM(2.0) * e[i] * de;
      }
    }
    out.V = V.range().to_interval();
    if (out.V.lower() < 0.0) out.V = Interval(0.0, std::max(0.0, out.V.upper()));
    out.Vdot = Vdot.range().to_interval();
    for (int k = 0; k < n; ++k) out.vdot_hint(k) = Vdot.g[k].mag();
    out.vdot_remainder = Vdot.r.mag();
  }

  // Validity: every margin certainly positive (with the safety fraction), the desired spots'
  // too.
  out.validity_hint = Eigen::VectorXd::Zero(n);
  bool valid = true;
  double worst = std::numeric_limits<double>::infinity();
  auto check_margin = [&](const TM& mg) {
    const FI v = mg.range();
    if (v.lower() - options.validity_safety * (v.upper() - v.lower()) > 0.0) return;
    valid = false;
    const double w = std::max(v.upper() - v.lower(), 1e-300);
    const double score = v.lower() / w;  // how deep 0 lies in the enclosure
    if (score < worst) {
      worst = score;
      for (int k = 0; k < n; ++k) out.validity_hint(k) = mg.g[k].mag();
    }
  };
  for (const TM& mg : margins) check_margin(mg);
  for (const TM& mg : SA.tm.margins.value) check_margin(mg);
  interval_detail::undefined_flag = saved_flag;
  out.defined = defined;
  out.valid = valid && defined;
  return out;
}

}  // namespace slvs::inline verify
