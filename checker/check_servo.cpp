// The checker's servo system ("servo_planar"): the reduced continuous planar loop rebuilt from
// the certificate's scenario_toml, enclosed in MPFI two ways (Taylor models, and natural values
// with mean-value forms), sampled by the full-pose simulator, with the checker's own list of
// what the proof covers (servo_refusals).
#include <slvs/checker/check_systems.hpp>

#include <Eigen/Core>
#include <unsupported/Eigen/AutoDiff>

#include <algorithm>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>

#include <slvs/scenario/scenario_toml.hpp>
#include <slvs/servo/plane_rate.hpp>
#include <slvs/servo/servo_system.hpp>
#include <slvs/verify/interval_servo_loop.hpp>
#include <slvs/verify/interval_servo_models.hpp>
#include <slvs/verify/interval_taylor.hpp>
#include <slvs/verify/interval_taylor2.hpp>

namespace slvs::inline checker {

// Taylor models over MPFI: first order in (x, p) for the loop (symbols 0..2 the states, 3.. the
// parameters), second order in p for the parameter-only stage (symbols 0..m-1).
using CheckTM = TaylorModel<servo_loop::kMaxDim, MpfiInterval>;
using CheckTM2 = TaylorModel2<servo_loop::kSlots, MpfiInterval>;

// The scalar helpers interval_servo_loop.hpp asks for (found by argument-dependent lookup).
[[maybe_unused]] static double mid_of(const CheckTM& v) {
  return v.c.mid();
}
[[maybe_unused]] static double mid_of(const CheckTM2& v) {
  return v.c.mid();
}
[[maybe_unused]] static void mark_undefined_for(const CheckTM&) {
  mpfi_undefined_flag = true;
}
[[maybe_unused]] static void mark_undefined_for(const CheckTM2&) {
  mpfi_undefined_flag = true;
}
[[maybe_unused]] static CheckTM sq(const CheckTM& v) {
  return square(v);
}
[[maybe_unused]] static CheckTM2 sq(const CheckTM2& v) {
  return square(v);
}
[[maybe_unused]] static CheckTM atan_t(const CheckTM& v) {
  return CheckTM::atan_with(v, atan(v.c));
}
[[maybe_unused]] static CheckTM2 atan_t(const CheckTM2& v) {
  return CheckTM2::atan_with(v, atan(v.c));
}

namespace detail {
namespace {

using namespace servo_loop;
using ADM = Eigen::AutoDiffScalar<Eigen::Matrix<MI, kMaxDim, 1>>;
using ADT = Eigen::AutoDiffScalar<Eigen::Matrix<CheckTM, 3, 1>>;

int slot_of_key(const std::string& key) {
  if (key == "errors.fx_scale") return 0;
  if (key == "errors.fy_scale") return 1;
  if (key == "errors.u0_offset") return 2;
  if (key == "errors.v0_offset") return 3;
  if (key == "controller.gain") return 4;
  bad("parameters: unknown key '" + key + "'");
}

MI intersect(const MI& a, const MI& b) {
  const double lo = std::max(a.lower(), b.lower()), hi = std::min(a.upper(), b.upper());
  if (!(lo <= hi)) return a;  // cannot happen for enclosures of the same value
  return MI(lo, hi);
}

class ServoChecked final : public CheckedSystem {
 public:
  ServoChecked(const Scenario& scenario, std::vector<std::string> keys, const Quadratic& V,
               int subdivisions)
      : scenario_(scenario), keys_(std::move(keys)), V_(V), K_(std::max(1, subdivisions)) {
    sys_ = build_servo_system(scenario);
    const double nominal[kSlots] = {scenario.errors.fx_scale, scenario.errors.fy_scale,
                                    scenario.errors.u0_offset, scenario.errors.v0_offset,
                                    scenario.controller.gain};
    for (int i = 0; i < kSlots; ++i) nominal_[i] = nominal[i];
    for (const std::string& k : keys_) slots_.push_back(slot_of_key(k));
    c_ = loop_constants(sys_, scenario.controller.interaction, true);
  }

  int states() const override { return 3; }
  int parameters() const override { return int(slots_.size()); }
  Eigen::VectorXd equilibrium() const override { return c_.x_desired; }
  int methods() const override { return 2; }

  Enclosure enclose(const CBox& z, int method, bool want_vdot, bool want_jacobian) override {
    return method == 0 ? taylor(z, want_vdot, want_jacobian)
                       : mean_value(z, want_vdot, want_jacobian);
  }

  Sample sample(const Eigen::VectorXd& z) override;
  // What the loop's formulas get wrong for this system, or "": with every DOF controlled and more
  // than 3 features, applied_screw solves normal equations that are singular on a plane (L has
  // rank 3 there) where the controller uses the minimum-norm pseudo-inverse
  // (tests/test_loop_formulas.cpp, DISABLED_PointsWithAllDof).
  std::string formula_refusal() const {
    if (!c_.plane_dof && c_.n_e > 3)
      return "controller.dof: \"all\" with more than 3 features (the reduced loop's least-squares "
             "solve is singular on a plane)";
    return "";
  }
  std::vector<std::string> check_equilibrium(const std::vector<CBox>& cells) override;

 private:
  template <class T>
  LoopParams<T> params(const std::vector<T>& p) const {
    std::vector<T> s;
    for (int i = 0; i < kSlots; ++i) s.push_back(T(nominal_[i]));
    for (std::size_t j = 0; j < slots_.size(); ++j) s[slots_[j]] = p[j];
    return {s[0], s[1], s[2], s[3], s[4]};
  }

  struct Stage {
    StageA<CheckTM> tm;
    bool defined = false;
  };
  std::shared_ptr<const Stage> stage_over(const CBox& z);
  std::vector<CheckTM> e_slope(const Vec3<CheckTM>& xt, const std::vector<CheckTM>& pt,
                               const Stage& stage) const;
  Enclosure taylor(const CBox& z, bool want_vdot, bool want_jacobian);
  Enclosure mean_value(const CBox& z, bool want_vdot, bool want_jacobian) const;
  std::shared_ptr<const ServoSystem> system_at(const Eigen::VectorXd& p);

  Scenario scenario_;
  std::vector<std::string> keys_;
  Quadratic V_;
  int K_;
  ServoSystem sys_;
  Constants c_;
  std::vector<int> slots_;
  double nominal_[kSlots] = {0, 0, 0, 0, 0};
  std::mutex mutex_;
  std::map<std::vector<double>, std::shared_ptr<const Stage>> stages_;
  std::map<std::vector<double>, std::shared_ptr<const ServoSystem>> systems_;
};

// The stage over the parameter part of z (cached by the parameter box): second-order models on
// K^m sub-boxes for the remainder of a first-order model in the loop's parameter symbols
// (interval_servo_models.hpp; TaylorModel::variable and TaylorModel2::variable give the same
// midpoint and half-width, so the symbols agree).
std::shared_ptr<const ServoChecked::Stage> ServoChecked::stage_over(const CBox& z) {
  const int m = parameters();
  std::vector<double> key;
  for (int j = 0; j < m; ++j) key.push_back(z.lo(3 + j)), key.push_back(z.hi(3 + j));
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = stages_.find(key);
    if (it != stages_.end()) return it->second;
  }
  auto entry = std::make_shared<Stage>();
  clear_mpfi_undefined();
  std::vector<MI> P;
  for (int j = 0; j < m; ++j) P.push_back(z[3 + j]);
  const auto to_params = [this](const auto& p) { return params(p); };
  entry->tm = subdivided_stage<CheckTM, CheckTM2>(c_, to_params, P, K_);
  entry->defined = !mpfi_undefined();
  std::lock_guard<std::mutex> lock(mutex_);
  if (stages_.size() > 4096) stages_.clear();
  return stages_.emplace(std::move(key), entry).first->second;
}

// e in its slope form at the desired plane (slope_form_at_desired), from the features over
// hull(X, x_d) x P. Empty when the evaluation is undefined; leaves the undefined flag as it was.
std::vector<CheckTM> ServoChecked::e_slope(const Vec3<CheckTM>& xt, const std::vector<CheckTM>& pt,
                                           const Stage& stage) const {
  const bool was_undefined = mpfi_undefined();
  clear_mpfi_undefined();
  Vec3<ADT> xh;
  for (int i = 0; i < 3; ++i) {
    const MI box = xt(i).range(), hull_i = hull(box, MI(c_.x_desired(i)));
    xh(i) = ADT(CheckTM::variable(hull_i, i), 3, i);
  }
  const std::vector<ADT> pa(pt.begin(), pt.end());
  const ImagePoints<ADT> spots = measure<ADT>(c_, xh, params(pa), nullptr);
  const VecX<ADT> s = feature_values<ADT>(c_, spots, ADT(stage.tm.a_star));
  std::vector<CheckTM> out;
  if (!mpfi_undefined()) out = slope_form_at_desired(c_, s, xt);
  if (was_undefined)
    mpfi_undefined_flag = true;
  else
    clear_mpfi_undefined();
  return out;
}

// Taylor models over MPFI: the stage as first-order models in the parameter symbols (above),
// the loop as first-order models in (x, p), d/dx by forward-mode autodiff over them. The
// first-order dependence on p that G(p) and e(x, p) share then cancels, which intervals alone
// cannot do.
Enclosure ServoChecked::taylor(const CBox& z, bool want_vdot, bool want_jacobian) {
  const int m = parameters();
  Enclosure out;
  std::vector<CheckTM> pt;
  for (int j = 0; j < m; ++j) pt.push_back(CheckTM::variable(z[3 + j], 3 + j));
  const std::shared_ptr<const Stage> stage = stage_over(z);
  if (!stage->defined) return out;
  clear_mpfi_undefined();
  Vec3<CheckTM> xt;
  for (int i = 0; i < 3; ++i) xt(i) = CheckTM::variable(z[i], i);
  Vec3<CheckTM> f;
  std::vector<CheckTM> margins;
  if (want_jacobian) {
    Vec3<ADT> xa;
    for (int i = 0; i < 3; ++i) xa(i) = ADT(xt(i), 3, i);
    std::vector<ADT> pa(pt.begin(), pt.end());
    StageA<ADT> A = lift_stage<ADT>(stage->tm);
    LoopValue<ADT> v;
    evaluate_loop<ADT>(c_, xa, params(pa), A, nullptr, v);
    out.J = MatI(3, 3);
    for (int i = 0; i < 3; ++i) {
      f(i) = v.f(i).value();
      for (int k = 0; k < 3; ++k)
        out.J(i, k) = v.f(i).derivatives().size() > k ? v.f(i).derivatives()(k).range() : MI(0.0);
    }
    for (const ADT& mg : v.margins.value) margins.push_back(mg.value());
  } else {
    const std::vector<CheckTM> slope = e_slope(xt, pt, *stage);
    const Tightener<CheckTM> tighten = [&](VecX<CheckTM>& e) {
      for (int i = 0; i < e.size() && i < int(slope.size()); ++i) {
        const MI a = e(i).range(), b = slope[i].range();
        if (b.upper() - b.lower() < a.upper() - a.lower()) e(i) = slope[i];
      }
    };
    LoopValue<CheckTM> v;
    evaluate_loop<CheckTM>(c_, xt, params(pt), stage->tm, &tighten, v);
    f = v.f;
    margins = v.margins.value;
  }
  for (const CheckTM& mg : stage->tm.margins.value) margins.push_back(mg);
  if (mpfi_undefined()) return out;
  out.valid = true;
  for (const CheckTM& mg : margins)
    if (!(mg.range().lower() > 0.0)) out.valid = false;
  out.f = VecI(3);
  for (int i = 0; i < 3; ++i) out.f(i) = f(i).range();
  if (want_vdot) {
    // dV/dt = 2 (x - x*)' P f as a model.
    CheckTM vdot(0.0);
    for (int i = 0; i < 3; ++i) {
      CheckTM Pd(0.0);
      for (int j = 0; j < 3; ++j) Pd += (xt(j) - CheckTM(V_.center(j))) * CheckTM(V_.P(i, j));
      vdot += CheckTM(2.0) * Pd * f(i);
    }
    out.Vdot = vdot.range();
  }
  out.defined = !mpfi_undefined();
  return out;
}

// f and the margins over the box by autodiff over MPFI intervals (natural values and gradients
// over the box) and at the centre (point intervals): mean-value forms g(z_c) + grad g(Z)(Z - z_c)
// intersected with the natural values.
Enclosure ServoChecked::mean_value(const CBox& z, bool want_vdot, bool want_jacobian) const {
  const int m = parameters(), D = 3 + m;
  Enclosure out;
  clear_mpfi_undefined();
  std::vector<ADM> pa;
  for (int j = 0; j < m; ++j) pa.push_back(ADM(z[3 + j], kMaxDim, 3 + j));
  Vec3<ADM> xa;
  for (int i = 0; i < 3; ++i) xa(i) = ADM(z[i], kMaxDim, i);
  const LoopParams<ADM> lpa = params(pa);
  const StageA<ADM> Aa = stage_a<ADM>(c_, lpa);
  LoopValue<ADM> va;
  evaluate_loop<ADM>(c_, xa, lpa, Aa, nullptr, va);
  const Eigen::VectorXd zc = z.mid();
  std::vector<MI> pc;
  for (int j = 0; j < m; ++j) pc.push_back(MI(zc(3 + j)));
  const Vec3<MI> xc(MI(zc(0)), MI(zc(1)), MI(zc(2)));
  const LoopParams<MI> lpc = params(pc);
  const StageA<MI> Ac = stage_a<MI>(c_, lpc);
  LoopValue<MI> vc;
  evaluate_loop<MI>(c_, xc, lpc, Ac, nullptr, vc);
  if (mpfi_undefined()) return out;
  auto deriv = [&](const ADM& a, int k) {
    return a.derivatives().size() > k ? a.derivatives()(k) : MI(0.0);
  };
  auto mean_value_form = [&](const MI& at_center, const ADM& over_box) {
    MI s = at_center;
    for (int k = 0; k < D; ++k) s += deriv(over_box, k) * (z[k] - MI(zc(k)));
    return intersect(over_box.value(), s);
  };
  out.valid = true;
  auto check_margins = [&](const Margins<ADM>& box, const Margins<MI>& center) {
    for (std::size_t i = 0; i < box.value.size(); ++i)
      if (!(mean_value_form(center.value[i], box.value[i]).lower() > 0.0)) out.valid = false;
  };
  check_margins(va.margins, vc.margins);
  check_margins(Aa.margins, Ac.margins);
  out.f = VecI(3);
  for (int i = 0; i < 3; ++i) out.f(i) = mean_value_form(vc.f(i), va.f(i));
  if (want_jacobian) {
    out.J = MatI(3, 3);
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 3; ++k) out.J(i, k) = deriv(va.f(i), k);
  }
  if (want_vdot) {
    // g = 2 (x - x*)' P f: natural, and mean-value with grad_x g = 2 P f + 2 J_x' P d,
    // grad_p g = 2 J_p' P d.
    Eigen::Matrix<MI, 3, 1> d, Pd, dcen, Pdc;
    for (int i = 0; i < 3; ++i) {
      d(i) = z[i] - MI(V_.center(i));
      dcen(i) = MI(zc(i)) - MI(V_.center(i));
    }
    for (int i = 0; i < 3; ++i) {
      Pd(i) = MI(0.0), Pdc(i) = MI(0.0);
      for (int j = 0; j < 3; ++j)
        Pd(i) += MI(V_.P(i, j)) * d(j), Pdc(i) += MI(V_.P(i, j)) * dcen(j);
    }
    MI natural(0.0), gc(0.0);
    for (int i = 0; i < 3; ++i) {
      natural += MI(2.0) * Pd(i) * va.f(i).value();
      gc += MI(2.0) * Pdc(i) * vc.f(i);
    }
    MI mv = gc;
    for (int k = 0; k < D; ++k) {
      MI grad(0.0);
      if (k < 3)
        for (int j = 0; j < 3; ++j) grad += MI(2.0 * V_.P(k, j)) * va.f(j).value();
      for (int i = 0; i < 3; ++i) grad += MI(2.0) * deriv(va.f(i), k) * Pd(i);
      mv += grad * (z[k] - MI(zc(k)));
    }
    out.Vdot = intersect(natural, mv);
  }
  out.defined = !mpfi_undefined();
  return out;
}

// The full-pose system with the parameters p (cached; the centres of one parameter cell share
// theirs).
std::shared_ptr<const ServoSystem> ServoChecked::system_at(const Eigen::VectorXd& p) {
  const std::vector<double> key(p.data(), p.data() + p.size());
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = systems_.find(key);
    if (it != systems_.end()) return it->second;
  }
  Scenario s = scenario_;
  for (std::size_t j = 0; j < keys_.size(); ++j) s = with_scenario_number(s, keys_[j], p(j));
  auto sys = std::make_shared<const ServoSystem>(build_servo_system(s));
  std::lock_guard<std::mutex> lock(mutex_);
  if (systems_.size() > 4096) systems_.clear();
  return systems_.emplace(key, std::move(sys)).first->second;
}

// The full-pose simulator at (x, p) (full_pose_plane_rate: the screw evaluate_pose applies at the
// pose whose true plane is x, the plane's rate by a central difference of exp(+-h v), error
// about 1e-11 at h = 1e-5 s); the tolerance 1e-7 (1 + |f|) leaves four orders.
Sample ServoChecked::sample(const Eigen::VectorXd& z) {
  Sample out;
  try {
    const std::shared_ptr<const ServoSystem> sys = system_at(z.tail(parameters()));
    const FullPosePlaneRate rate = full_pose_plane_rate(*sys, z.head<3>());
    out.defined = true;
    out.valid = rate.evaluation.valid;
    if (!out.valid) return out;
    out.f = rate.f;
    out.tolerance = 1e-7 * (1.0 + out.f.cwiseAbs().maxCoeff());
  } catch (const std::exception& e) {
    out.defined = false;
    out.why = e.what();
  }
  return out;
}

// f(x*; p) = 0 for every p of each cell. With s* taught the checker's stage computes s*(p) as the
// features of the spots at x* = x_d under p, so e(x_d; p) = s(x_d; p) - s*(p) = 0 identically and
// f = L_abg(x_d) G(p) e = 0: the identity is in the construction. Checked here two ways: the
// Taylor-model enclosures of e(x_d; P) and f(x_d; P) over each cell hold 0, and the full-pose
// simulator at x_d and the cell's centre sees e = 0 (to 1e-8) and a rate 0 (to its tolerance).
std::vector<std::string> ServoChecked::check_equilibrium(const std::vector<CBox>& cells) {
  std::vector<std::string> failures;
  for (const CBox& cell : cells) {
    CBox z;
    z.lo.resize(3 + cell.dim()), z.hi.resize(3 + cell.dim());
    z.lo << c_.x_desired, cell.lo;
    z.hi << c_.x_desired, cell.hi;
    const std::shared_ptr<const Stage> stage = stage_over(z);
    if (!stage->defined) {
      failures.push_back("the stage is not defined over " + box_text(cell));
      continue;
    }
    clear_mpfi_undefined();
    std::vector<CheckTM> pt;
    for (int j = 0; j < cell.dim(); ++j) pt.push_back(CheckTM::variable(z[3 + j], 3 + j));
    Vec3<CheckTM> xt;
    for (int i = 0; i < 3; ++i) xt(i) = CheckTM(MI(c_.x_desired(i)));
    LoopValue<CheckTM> v;
    evaluate_loop<CheckTM>(c_, xt, params(pt), stage->tm, nullptr, v);
    bool holds = !mpfi_undefined();
    for (int i = 0; holds && i < v.e.size(); ++i) holds = v.e(i).range().contains_zero();
    for (int i = 0; holds && i < 3; ++i) holds = v.f(i).range().contains_zero();
    if (!holds)
      failures.push_back("e(x_d; p) = 0 and f(x_d; p) = 0 not enclosed over " + box_text(cell));
    Eigen::VectorXd zc(3 + cell.dim());
    zc << c_.x_desired, cell.mid();
    const Sample s = sample(zc);
    if (!s.defined || !s.valid || s.f.cwiseAbs().maxCoeff() > s.tolerance)
      failures.push_back("the full-pose simulator does not rest at x_d for p = " + box_text(cell));
    else {
      const std::shared_ptr<const ServoSystem> sys = system_at(cell.mid());
      const Evaluation ev = evaluate_pose(*sys, pose_for_plane(*sys, c_.x_desired));
      if (!(ev.e.cwiseAbs().maxCoeff() <= 1e-8))
        failures.push_back("the full-pose simulator's e(x_d) is not 0 for p = " + box_text(cell));
    }
    if (failures.size() > 10) break;
  }
  return failures;
}

}  // namespace

std::vector<std::string> servo_refusals(const Scenario& s, const std::vector<std::string>& keys) {
  std::vector<std::string> out;
  const auto refuse = [&](const std::string& key, const std::string& why) {
    out.push_back(key + ": " + why + " (the certified loop does not represent it)");
  };
  if (s.camera.k1 != 0.0) refuse("camera.k1", "lens distortion");
  if (s.camera.k2 != 0.0) refuse("camera.k2", "lens distortion");
  if (s.controller.max_linear_speed != 0.0)
    refuse("controller.max_linear_speed", "speed saturation");
  if (s.controller.max_angular_speed != 0.0)
    refuse("controller.max_angular_speed", "speed saturation");
  if (s.controller.gain_at_zero != 0.0) refuse("controller.gain_at_zero", "an adaptive gain");
  if (s.surface.type != SurfaceType::kPlane) refuse("surface.type", "a surface other than a plane");
  if (s.task.features == FeatureSetKind::kObjectPoints)
    refuse("task.features", "object_points (not laser spots)");
  if (s.task.desired != DesiredSource::kTaught)
    refuse("task.desired", "s* from the model (only taught s* is checked)");
  if (s.simulation.mode != SimulationMode::kContinuous)
    refuse("simulation.mode", "discrete time (the proof is about the continuous loop)");
  for (std::size_t i = 0; i < keys.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (keys[i] == keys[j]) refuse("parameters", "'" + keys[i] + "' given twice");
  return out;
}

std::unique_ptr<CheckedSystem> make_servo_system(const json& j, const CheckOptions& options,
                                                 CBox& parameter_box,
                                                 std::vector<std::string>& refusals) {
  const json& toml = field(j, "scenario_toml", "");
  if (!toml.is_string()) bad("scenario_toml: expected a string");
  Scenario scenario;
  try {
    scenario = parse_scenario(toml.get<std::string>());
  } catch (const std::exception& e) {
    bad(std::string("scenario_toml: ") + e.what());
  }
  std::vector<std::string> keys;
  parameter_box = read_parameter_box(field(j, "parameters", ""), "parameters", keys);
  for (const std::string& key : keys) (void)slot_of_key(key);
  refusals = servo_refusals(scenario, keys);
  if (!refusals.empty()) return nullptr;
  const json& cand = field(j, "candidate", "");
  Quadratic V{matrix_of(field(cand, "P", "candidate."), "candidate.P", 3, 3),
              vector_of(field(cand, "center", "candidate."), "candidate.center", 3)};
  std::unique_ptr<ServoChecked> checked;
  try {
    checked = std::make_unique<ServoChecked>(scenario, keys, V, options.stage_subdivisions);
  } catch (const ServoError& e) {
    bad(std::string("scenario_toml: ") + e.what());
  }
  const std::string wrong = checked->formula_refusal();
  if (!wrong.empty()) {
    refusals.push_back(wrong + " (the certified loop does not represent it)");
    return nullptr;
  }
  return checked;
}

}  // namespace detail
}  // namespace slvs::inline checker
