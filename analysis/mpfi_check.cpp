// The independent certificate checker (certify_check.hpp), in MPFI.
#include <slvs/analysis/certify_check.hpp>

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <unsupported/Eigen/AutoDiff>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <tuple>
#ifdef _OPENMP
#include <omp.h>
#endif

#include <slvs/analysis/interval_servo_loop.hpp>
#include <slvs/analysis/interval_servo_models.hpp>
#include <slvs/analysis/interval_taylor.hpp>
#include <slvs/analysis/interval_taylor2.hpp>
#include <slvs/analysis/mpfi_interval.hpp>
#include <slvs/sim/scenario_toml.hpp>

namespace slvs {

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

namespace {

using json = nlohmann::json;
using MI = MpfiInterval;
using namespace servo_loop;
using ADM = Eigen::AutoDiffScalar<Eigen::Matrix<MI, kMaxDim, 1>>;

[[noreturn]] void bad(const std::string& what) {
  throw std::runtime_error("certificate: " + what);
}

const json& field(const json& j, const char* key, const std::string& where) {
  if (!j.is_object() || !j.contains(key)) bad(where + key + ": missing");
  return j.at(key);
}

double number(const json& j, const std::string& name) {
  if (!j.is_number()) bad(name + ": expected a number");
  return j.get<double>();
}

Eigen::VectorXd vector_of(const json& j, const std::string& name, int n = -1) {
  if (!j.is_array() || (n >= 0 && int(j.size()) != n))
    bad(name + ": expected an array" + (n >= 0 ? " of " + std::to_string(n) + " numbers" : ""));
  Eigen::VectorXd v(j.size());
  for (std::size_t i = 0; i < j.size(); ++i) v(i) = number(j[i], name);
  return v;
}

struct CBox {
  Eigen::VectorXd lo, hi;
};

struct Leaf {
  CBox box;
  std::string verdict;
};

// Reads a preorder tree: a leaf is a verdict string, an internal node [dim, value].
std::vector<Leaf> read_tree(const json& t, const std::string& name, int D, CBox& root) {
  const json& r = field(t, "root", name + ".");
  root.lo = vector_of(field(r, "lower", name + ".root."), name + ".root.lower", D);
  root.hi = vector_of(field(r, "upper", name + ".root."), name + ".root.upper", D);
  for (int k = 0; k < D; ++k)
    if (!(root.lo(k) <= root.hi(k))) bad(name + ".root: lower above upper");
  const json& nodes = field(t, "tree", name + ".");
  if (!nodes.is_array()) bad(name + ".tree: expected an array");
  std::vector<Leaf> out;
  std::vector<CBox> stack{root};
  std::size_t i = 0;
  while (!stack.empty()) {
    if (i >= nodes.size()) bad(name + ".tree: truncated");
    CBox b = stack.back();
    stack.pop_back();
    const json& n = nodes[i++];
    if (n.is_string()) {
      out.push_back({b, n.get<std::string>()});
      continue;
    }
    if (!n.is_array() || n.size() != 2 || !n[0].is_number_integer())
      bad(name + ".tree: node " + std::to_string(i - 1) + " is neither a verdict nor [dim, value]");
    const int d = n[0].get<int>();
    const double v = number(n[1], name + ".tree");
    if (d < 0 || d >= D || !(b.lo(d) < v && v < b.hi(d)))
      bad(name + ".tree: node " + std::to_string(i - 1) + " splits outside its box");
    CBox lower = b, upper = b;
    lower.hi(d) = v;
    upper.lo(d) = v;
    stack.push_back(upper);
    stack.push_back(lower);
  }
  if (i != nodes.size()) bad(name + ".tree: overlong");
  return out;
}

// The loop's constants from the scenario (as interval_servo.cpp builds them, re-derived).
struct Model {
  ServoSystem sys;
  Constants c;
  std::vector<int> slots;  // parameter j -> slot (fx_scale, fy_scale, u0_offset, v0_offset, gain)
  double nominal[5] = {0, 0, 0, 0, 0};
  Eigen::Matrix3d P;
  Eigen::Vector3d center;
  int m = 0;

  template <class T>
  LoopParams<T> params(const std::vector<T>& p) const {
    std::vector<T> s;
    for (int i = 0; i < 5; ++i) s.push_back(T(nominal[i]));
    for (int j = 0; j < m; ++j) s[slots[j]] = p[j];
    return {s[0], s[1], s[2], s[3], s[4]};
  }
};

int slot_of_key(const std::string& key) {
  if (key == "errors.fx_scale") return 0;
  if (key == "errors.fy_scale") return 1;
  if (key == "errors.u0_offset") return 2;
  if (key == "errors.v0_offset") return 3;
  if (key == "controller.gain") return 4;
  bad("parameters: unknown key '" + key + "'");
}

// Enclosures over one box z = (x, p) of f, the validity margins, V and dV/dt (quadratic V).
struct Eval {
  bool defined = false;
  MI V, Vdot;
  MI min_margin;  // smallest margin enclosure's lower bound matters
  bool valid = false;
  Eigen::Matrix<MI, 3, 3> J;
};

MI intersect(const MI& a, const MI& b) {
  const double lo = std::max(a.lower(), b.lower()), hi = std::min(a.upper(), b.upper());
  if (!(lo <= hi)) return a;  // cannot happen for enclosures of the same value
  return MI(lo, hi);
}

MI quadratic_V(const Model& M, const CBox& z) {
  Eigen::Matrix<MI, 3, 1> d, dc, Pd;
  Eigen::Vector3d zc;
  for (int i = 0; i < 3; ++i) {
    zc(i) = MI(z.lo(i), z.hi(i)).mid();
    d(i) = MI(z.lo(i), z.hi(i)) - MI(M.center(i));
    dc(i) = MI(zc(i)) - MI(M.center(i));
  }
  MI natural(0.0), vc(0.0), slope(0.0);
  for (int i = 0; i < 3; ++i) {
    Pd(i) = MI(0.0);
    for (int j = 0; j < 3; ++j) {
      natural += MI(M.P(i, j)) * d(i) * d(j);
      vc += MI(M.P(i, j)) * dc(i) * dc(j);
      Pd(i) += MI(M.P(i, j)) * d(j);
    }
  }
  for (int i = 0; i < 3; ++i) slope += MI(2.0) * Pd(i) * (MI(z.lo(i), z.hi(i)) - MI(zc(i)));
  MI v = intersect(natural, vc + slope);
  if (v.lower() < 0.0) v = MI(0.0, std::max(0.0, v.upper()));
  return v;
}

// f, margins over the box by autodiff (natural values and gradients over the box), and at the
// centre (point intervals): mean-value forms.
Eval evaluate(const Model& M, const CBox& z, bool want_vdot, bool want_jacobian) {
  const int m = M.m, D = 3 + m;
  Eval out;
  clear_mpfi_undefined();
  // Over the box, with derivatives in every variable.
  std::vector<ADM> pa;
  for (int j = 0; j < m; ++j) pa.push_back(ADM(MI(z.lo(3 + j), z.hi(3 + j)), kMaxDim, 3 + j));
  Vec3<ADM> xa;
  for (int i = 0; i < 3; ++i) xa(i) = ADM(MI(z.lo(i), z.hi(i)), kMaxDim, i);
  const LoopParams<ADM> lpa = M.params(pa);
  const StageA<ADM> Aa = stage_a<ADM>(M.c, lpa);
  LoopValue<ADM> va;
  evaluate_loop<ADM>(M.c, xa, lpa, Aa, nullptr, va);
  // At the centre.
  Eigen::VectorXd zc(D);
  for (int k = 0; k < D; ++k) zc(k) = MI(z.lo(k), z.hi(k)).mid();
  std::vector<MI> pc;
  for (int j = 0; j < m; ++j) pc.push_back(MI(zc(3 + j)));
  const Vec3<MI> xc(MI(zc(0)), MI(zc(1)), MI(zc(2)));
  const LoopParams<MI> lpc = M.params(pc);
  const StageA<MI> Ac = stage_a<MI>(M.c, lpc);
  LoopValue<MI> vc;
  evaluate_loop<MI>(M.c, xc, lpc, Ac, nullptr, vc);
  if (mpfi_undefined()) return out;
  auto deriv = [&](const ADM& a, int k) {
    return a.derivatives().size() > k ? a.derivatives()(k) : MI(0.0);
  };
  auto mean_value = [&](const MI& at_center, const ADM& over_box) {
    MI s = at_center;
    for (int k = 0; k < D; ++k) s += deriv(over_box, k) * (MI(z.lo(k), z.hi(k)) - MI(zc(k)));
    return intersect(over_box.value(), s);
  };
  // Validity: every margin (the loop's and the desired spots') certainly > 0.
  out.valid = true;
  auto check_margins = [&](const Margins<ADM>& box, const Margins<MI>& center) {
    for (std::size_t i = 0; i < box.value.size(); ++i) {
      const MI mg = mean_value(center.value[i], box.value[i]);
      if (!(mg.lower() > 0.0)) out.valid = false;
    }
  };
  check_margins(va.margins, vc.margins);
  check_margins(Aa.margins, Ac.margins);
  if (want_jacobian)
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 3; ++k) out.J(i, k) = deriv(va.f(i), k);
  out.V = quadratic_V(M, z);
  if (want_vdot) {
    // g = 2 (x - x*)' P f: natural, and mean-value with grad_x g = 2 P f + 2 J_x' P d,
    // grad_p g = 2 J_p' P d.
    Eigen::Matrix<MI, 3, 1> d, Pd, dcen, Pdc;
    for (int i = 0; i < 3; ++i) {
      d(i) = MI(z.lo(i), z.hi(i)) - MI(M.center(i));
      dcen(i) = MI(zc(i)) - MI(M.center(i));
    }
    for (int i = 0; i < 3; ++i) {
      Pd(i) = MI(0.0), Pdc(i) = MI(0.0);
      for (int j = 0; j < 3; ++j) Pd(i) += MI(M.P(i, j)) * d(j), Pdc(i) += MI(M.P(i, j)) * dcen(j);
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
        for (int j = 0; j < 3; ++j) grad += MI(2.0 * M.P(k, j)) * va.f(j).value();
      for (int i = 0; i < 3; ++i) grad += MI(2.0) * deriv(va.f(i), k) * Pd(i);
      mv += grad * (MI(z.lo(k), z.hi(k)) - MI(zc(k)));
    }
    out.Vdot = intersect(natural, mv);
  }
  out.defined = !mpfi_undefined();
  return out;
}

// The same enclosures from Taylor models over MPFI: the parameter-only stage (s*, L*, G and the
// desired spots' margins) as first-order models in the parameter symbols, whose remainder is the
// hull over K^m sub-boxes of the range of a second-order model of what the affine part misses
// (cached per parameter box); then the loop as first-order models in (x, p), with d/dx by
// forward-mode autodiff over them. The first-order dependence on p that G(p) and e(x, p) share
// then cancels, which intervals alone cannot do: over a parameter cell of the target
// certificate, the natural extension of L* is hundreds of times wider than its variation.
class TaylorEvaluator {
 public:
  using ADT = Eigen::AutoDiffScalar<Eigen::Matrix<CheckTM, 3, 1>>;

  TaylorEvaluator(const Model& model, int subdivisions) : M_(model), K_(subdivisions) {}

  Eval evaluate(const CBox& z, bool want_vdot, bool want_jacobian) {
    const int m = M_.m;
    Eval out;
    std::vector<CheckTM> pt;
    for (int j = 0; j < m; ++j)
      pt.push_back(CheckTM::variable(MI(z.lo(3 + j), z.hi(3 + j)), 3 + j));
    const std::shared_ptr<const Stage> stage = stage_over(z);
    if (!stage->defined) return out;
    clear_mpfi_undefined();
    Vec3<CheckTM> xt;
    for (int i = 0; i < 3; ++i) xt(i) = CheckTM::variable(MI(z.lo(i), z.hi(i)), i);
    Vec3<CheckTM> f;
    std::vector<CheckTM> margins;
    if (want_jacobian) {
      Vec3<ADT> xa;
      for (int i = 0; i < 3; ++i) xa(i) = ADT(xt(i), 3, i);
      std::vector<ADT> pa(pt.begin(), pt.end());
      StageA<ADT> A = lift_stage<ADT>(stage->tm);
      LoopValue<ADT> v;
      evaluate_loop<ADT>(M_.c, xa, M_.params(pa), A, nullptr, v);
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
      evaluate_loop<CheckTM>(M_.c, xt, M_.params(pt), stage->tm, &tighten, v);
      f = v.f;
      margins = v.margins.value;
    }
    for (const CheckTM& mg : stage->tm.margins.value) margins.push_back(mg);
    if (mpfi_undefined()) return out;
    out.valid = true;
    for (const CheckTM& mg : margins)
      if (!(mg.range().lower() > 0.0)) out.valid = false;
    out.V = quadratic_V(M_, z);
    if (want_vdot) {
      // dV/dt = 2 (x - x*)' P f as a model.
      CheckTM vdot(0.0);
      for (int i = 0; i < 3; ++i) {
        CheckTM Pd(0.0);
        for (int j = 0; j < 3; ++j) Pd += (xt(j) - CheckTM(M_.center(j))) * CheckTM(M_.P(i, j));
        vdot += CheckTM(2.0) * Pd * f(i);
      }
      out.Vdot = vdot.range();
    }
    out.defined = !mpfi_undefined();
    return out;
  }

 private:
  struct Stage {
    StageA<CheckTM> tm;
    bool defined = false;
  };

  // e in its slope form at the desired plane (slope_form_at_desired, interval_servo_models.hpp),
  // from the features over hull(X, x_d) x P. Empty when s* is not taught or the evaluation is
  // undefined; leaves the undefined flag as it found it.
  std::vector<CheckTM> e_slope(const Vec3<CheckTM>& xt, const std::vector<CheckTM>& pt,
                               const Stage& stage) const {
    if (!M_.c.taught) return {};
    const bool was_undefined = mpfi_undefined();
    clear_mpfi_undefined();
    Vec3<ADT> xh;
    for (int i = 0; i < 3; ++i) {
      const MI box = xt(i).range(), hull_i = hull(box, MI(M_.c.x_desired(i)));
      xh(i) = ADT(CheckTM::variable(hull_i, i), 3, i);
    }
    const std::vector<ADT> pa(pt.begin(), pt.end());
    const ImagePoints<ADT> spots = measure<ADT>(M_.c, xh, M_.params(pa), nullptr);
    const VecX<ADT> s = feature_values<ADT>(M_.c, spots, ADT(stage.tm.a_star));
    std::vector<CheckTM> out;
    if (!mpfi_undefined()) out = slope_form_at_desired(M_.c, s, xt);
    if (was_undefined)
      mpfi_undefined_flag = true;
    else
      clear_mpfi_undefined();
    return out;
  }

  // The stage over the parameter part of z (cached by the parameter box).
  std::shared_ptr<const Stage> stage_over(const CBox& z) {
    const int m = M_.m;
    std::vector<double> key;
    for (int j = 0; j < m; ++j) key.push_back(z.lo(3 + j)), key.push_back(z.hi(3 + j));
    {
      std::lock_guard<std::mutex> lock(mutex_);
      const auto it = cache_.find(key);
      if (it != cache_.end()) return it->second;
    }
    auto entry = std::make_shared<Stage>();
    clear_mpfi_undefined();
    entry->tm = compute_stage(z);
    entry->defined = !mpfi_undefined();
    std::lock_guard<std::mutex> lock(mutex_);
    if (cache_.size() > 4096) cache_.clear();
    return cache_.emplace(std::move(key), entry).first->second;
  }

  // Second-order models on K^m sub-boxes for the remainder of a first-order model in the
  // loop's parameter symbols (interval_servo_models.hpp; TaylorModel::variable and
  // TaylorModel2::variable give the same midpoint and half-width, so the symbols agree).
  StageA<CheckTM> compute_stage(const CBox& z) const {
    std::vector<MI> P;
    for (int j = 0; j < M_.m; ++j) P.push_back(MI(z.lo(3 + j), z.hi(3 + j)));
    const auto params = [this](const auto& p) { return M_.params(p); };
    return subdivided_stage<CheckTM, CheckTM2>(M_.c, params, P, K_);
  }

  const Model& M_;
  int K_;
  std::map<std::vector<double>, std::shared_ptr<const Stage>> cache_;
  std::mutex mutex_;
};

// The interval Cholesky factorisation of S runs with positive pivots (then every symmetric
// matrix in S is positive definite).
bool cholesky_ok(Eigen::Matrix<MI, 3, 3> S) {
  for (int j = 0; j < 3; ++j) {
    MI s = S(j, j);
    for (int k = 0; k < j; ++k) s -= square(S(j, k));
    if (!(s.lower() > 0.0)) return false;
    S(j, j) = sqrt(s);
    for (int i = j + 1; i < 3; ++i) {
      MI t = S(i, j);
      for (int k = 0; k < j; ++k) t -= S(i, k) * S(j, k);
      S(i, j) = t / S(j, j);
    }
  }
  return true;
}

// Rohn's bound after a congruence: T = D S D with D = diag(mid(S_ii)^-1/2) (exact doubles),
// T = Tc + E with |E| <= R entrywise, so lambda_min >= lambda_min(Tc) - rho(R), and
// rho(R) <= max_i (R v)_i / v_i for any v > 0 (Collatz-Wielandt).
bool rohn_ok(const Eigen::Matrix<MI, 3, 3>& S) {
  double d[3];
  for (int i = 0; i < 3; ++i) {
    const double m = S(i, i).mid();
    if (!(m > 0.0)) return false;
    d[i] = 1.0 / std::sqrt(m);
  }
  Eigen::Matrix<MI, 3, 3> C;
  Eigen::Matrix3d R;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const MI t = S(i, j) * MI(d[i]) * MI(d[j]);
      const double c = t.mid();
      C(i, j) = MI(c);
      R(i, j) = hull(MI(t.upper()) - MI(c), MI(c) - MI(t.lower())).upper();
    }
  Eigen::Vector3d v = Eigen::Vector3d::Ones();
  for (int it = 0; it < 10; ++it) v = (R * v + Eigen::Vector3d::Constant(1e-12)).normalized();
  MI rho(0.0);
  for (int i = 0; i < 3; ++i) {
    MI row(0.0);
    for (int j = 0; j < 3; ++j) row += MI(R(i, j)) * MI(v(j));
    rho = MI(std::max(rho.upper(), (row / MI(v(i))).upper()));
  }
  for (int i = 0; i < 3; ++i) C(i, i) = C(i, i) - MI(rho.upper());
  return cholesky_ok(C);
}

// Every symmetric matrix in S is positive definite: Rohn's bound (above), else midpoint-radius
// (lambda_min(Sc) - |R|_F, checked by a Cholesky factorisation in MPFI), else interval Cholesky
// of S itself.
bool positive_definite(const Eigen::Matrix<MI, 3, 3>& S) {
  if (rohn_ok(S)) return true;
  Eigen::Matrix<MI, 3, 3> C;
  MI r2(0.0);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const double c = S(i, j).mid();
      const MI r = hull(MI(S(i, j).upper()) - MI(c), MI(c) - MI(S(i, j).lower()));
      C(i, j) = MI(c);
      r2 += square(MI(r.upper()));
    }
  const double shift = sqrt(r2).upper();
  for (int i = 0; i < 3; ++i) C(i, i) = C(i, i) - MI(shift);
  return cholesky_ok(C) || cholesky_ok(S);
}

struct Checker {
  Model M;
  std::unique_ptr<TaylorEvaluator> taylor;  // over M, set once M is built
  double c = 0, eps = 0;
  CBox root, local_root;
  int max_depth = 6, max_local_depth = 12;
  std::atomic<long> evaluations{0};

  bool in_H(const CBox& b) const {
    for (int i = 0; i < 3; ++i)
      if (!(local_root.lo(i) <= b.lo(i) && b.hi(i) <= local_root.hi(i))) return false;
    return true;
  }

  // V > eps on b (a face of H), bisecting the widest state dimension up to 10 levels.
  bool exceeds_eps(const CBox& b, int depth) const {
    if (quadratic_V(M, b).lower() > eps) return true;
    if (depth >= 10) return false;
    int d = 0;
    for (int k = 1; k < 3; ++k)
      if (b.hi(k) - b.lo(k) > b.hi(d) - b.lo(d)) d = k;
    const double mid = b.lo(d) + 0.5 * (b.hi(d) - b.lo(d));
    CBox lo = b, hi = b;
    lo.hi(d) = mid;
    hi.lo(d) = mid;
    return exceeds_eps(lo, depth + 1) && exceeds_eps(hi, depth + 1);
  }

  bool touches_boundary(const CBox& b) const {
    for (int i = 0; i < 3; ++i)
      if (b.lo(i) <= root.lo(i) || b.hi(i) >= root.hi(i)) return true;
    return false;
  }

  // -(P J + J' P) / 2.
  Eigen::Matrix<MI, 3, 3> negated_symmetric_part(const Eigen::Matrix<MI, 3, 3>& J) const {
    Eigen::Matrix<MI, 3, 3> S;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        MI pj(0.0), pi(0.0);
        for (int k = 0; k < 3; ++k) {
          pj += MI(M.P(i, k)) * J(k, j);
          pi += MI(M.P(j, k)) * J(k, i);
        }
        S(i, j) = -(pj + pi) * MI(0.5);
      }
    return S;
  }

  // The verdict's claim on b; empty when it holds, else why not.
  std::string claim(const CBox& b, const std::string& verdict) {
    ++evaluations;
    if (verdict == "outside") {
      const MI V = quadratic_V(M, b);
      return V.lower() > c ? "" : "V > c not proved";
    }
    if (verdict == "inner") {
      if (!in_H(b)) return "an inner box outside H";
      if (eps >= c) return "";  // {V <= c} lies in {V <= eps}, which the local leaves prove
      const MI V = quadratic_V(M, b);
      return V.upper() < eps ? "" : "V < eps not proved";
    }
    if (verdict == "outside the local level set") {  // a local leaf
      const MI V = quadratic_V(M, b);
      return V.lower() > eps ? "" : "V > eps not proved";
    }
    if (verdict == "decrease") {
      // Proved by the Taylor models, else by the mean-value forms (each sound on its own).
      const bool outside_eps_or_in_H = quadratic_V(M, b).lower() > eps || in_H(b);
      const Eval t = taylor->evaluate(b, true, false);
      if (t.defined && t.valid && t.Vdot.upper() < 0.0 && outside_eps_or_in_H) return "";
      const Eval e = evaluate(M, b, true, false);
      if (!t.defined && !e.defined) return "the loop is not defined over the box";
      if (!(t.defined && t.valid) && !(e.defined && e.valid))
        return "a validity margin > 0 not proved";
      if (!(t.defined && t.Vdot.upper() < 0.0) && !(e.defined && e.Vdot.upper() < 0.0))
        return "dV/dt < 0 not proved";
      if (!outside_eps_or_in_H) return "V > eps not proved outside H";
      return "";
    }
    if (verdict == "local") {
      // A piece outside {V <= eps} needs nothing: the local claim is about that set.
      if (quadratic_V(M, b).lower() > eps) return "";
      const Eval t = taylor->evaluate(b, false, true);
      const bool t_definite = t.defined && positive_definite(negated_symmetric_part(t.J));
      if (t.valid && t_definite) return "";
      const Eval e = evaluate(M, b, false, true);
      if (!t.defined && !e.defined) return "the loop is not defined over the box";
      if (!(t.defined && t.valid) && !(e.defined && e.valid))
        return "a validity margin > 0 not proved";
      if (!t_definite && !(e.defined && positive_definite(negated_symmetric_part(e.J))))
        return "sym(P J) negative definite not proved";
      return "";
    }
    return "unknown verdict '" + verdict + "'";
  }

  // The claim on b, bisecting on failure.
  std::string check(const CBox& b, const std::string& verdict, const CBox& scale, int depth) {
    const std::string why = claim(b, verdict);
    if (why.empty() || depth >= (verdict == "local" ? max_local_depth : max_depth)) return why;
    int d = -1;
    double best = 0.0;
    // The states (where the certifier's boxes are narrow) first; the parameters for the local
    // check only.
    const int upto = verdict == "local" ? int(b.lo.size()) : 3;
    for (int k = 0; k < upto; ++k) {
      const double w = scale.hi(k) - scale.lo(k);
      const double rel = w > 0 ? (b.hi(k) - b.lo(k)) / w : 0.0;
      if (rel > best) best = rel, d = k;
    }
    if (d < 0) return why;
    const double mid = b.lo(d) + 0.5 * (b.hi(d) - b.lo(d));
    if (!(mid > b.lo(d) && mid < b.hi(d))) return why;
    CBox lo = b, hi = b;
    lo.hi(d) = mid;
    hi.lo(d) = mid;
    const std::string a = check(lo, verdict, scale, depth + 1);
    if (!a.empty()) return a;
    return check(hi, verdict, scale, depth + 1);
  }
};

std::string box_text(const CBox& b) {
  std::string s = "[";
  char buf[64];
  for (int k = 0; k < b.lo.size(); ++k) {
    std::snprintf(buf, sizeof buf, "%s%.6g:%.6g", k ? ", " : "", b.lo(k), b.hi(k));
    s += buf;
  }
  return s + "]";
}

}  // namespace

CheckResult check_certificate(const std::string& text, const CheckOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    bad(std::string("not JSON: ") + e.what());
  }
  if (!j.is_object() || field(j, "format", "") != "slvs-certificate-1")
    bad("format: expected \"slvs-certificate-1\"");
  CheckResult res;
  auto fail = [&](const std::string& why) {
    ++res.failed;
    if (int(res.failures.size()) < options.max_failures) res.failures.push_back(why);
  };
  if (field(j, "verdict", "") != "certified") {
    fail("verdict: '" + field(j, "verdict", "").get<std::string>() + "', not certified");
    return res;
  }
  Checker ch;
  ch.max_depth = options.max_depth;
  ch.max_local_depth = options.max_local_depth;
  const json& cand = field(j, "candidate", "");
  if (field(cand, "kind", "candidate.") != "quadratic")
    bad("candidate.kind: only the quadratic candidate can be checked");
  const json& Pj = field(cand, "P", "candidate.");
  if (!Pj.is_array() || Pj.size() != 3) bad("candidate.P: expected 3 rows");
  for (int i = 0; i < 3; ++i) ch.M.P.row(i) = vector_of(Pj[i], "candidate.P", 3).transpose();
  ch.M.center = vector_of(field(cand, "center", "candidate."), "candidate.center", 3);
  if (!(ch.M.P - ch.M.P.transpose()).isZero(0.0)) bad("candidate.P: not symmetric");
  ch.c = number(field(j, "level", ""), "level");
  ch.eps = number(field(j, "eps", ""), "eps");
  // eps >= c: the local leaves prove the whole level set (the level set rule).
  if (!(ch.c > 0.0 && ch.eps > 0.0)) bad("level, eps: expected level > 0 and eps > 0");

  // The system.
  const std::string toml = field(j, "scenario_toml", "").get<std::string>();
  const Scenario scenario = parse_scenario(toml);
  if (scenario.task.desired != DesiredSource::kTaught)
    bad("scenario_toml: task.desired: only certificates with s* taught can be checked");
  Model& M = ch.M;
  M.sys = build_servo_system(scenario);
  const double nominal[5] = {scenario.errors.fx_scale, scenario.errors.fy_scale,
                             scenario.errors.u0_offset, scenario.errors.v0_offset,
                             scenario.controller.gain};
  for (int i = 0; i < 5; ++i) M.nominal[i] = nominal[i];
  if (scenario.controller.gain_at_zero > 0 &&
      scenario.controller.gain_at_zero != scenario.controller.gain)
    bad("scenario_toml: controller.gain_at_zero: an adaptive gain cannot be checked");
  const json& params = field(j, "parameters", "");
  if (!params.is_array()) bad("parameters: expected an array");
  Eigen::VectorXd plo(params.size()), phi(params.size());
  for (std::size_t k = 0; k < params.size(); ++k) {
    M.slots.push_back(slot_of_key(field(params[k], "key", "parameters[].").get<std::string>()));
    plo(k) = number(field(params[k], "lower", "parameters[]."), "parameters[].lower");
    phi(k) = number(field(params[k], "upper", "parameters[]."), "parameters[].upper");
  }
  M.m = int(params.size());
  try {
    M.c = loop_constants(M.sys, scenario.controller.interaction, true);
  } catch (const ServoError& e) {
    bad(std::string("scenario_toml: ") + e.what());
  }

  ch.taylor = std::make_unique<TaylorEvaluator>(ch.M, std::max(1, options.stage_subdivisions));

  // The trees.
  const int D = 3 + M.m;
  const std::vector<Leaf> shell = read_tree(field(j, "shell", ""), "shell", D, ch.root);
  const std::vector<Leaf> local = read_tree(field(j, "local", ""), "local", D, ch.local_root);
  for (const auto& [name, tree, leaves] :
       {std::tuple{"shell", &j["shell"], &shell}, std::tuple{"local", &j["local"], &local}}) {
    const json& boxes = field(*tree, "boxes", std::string(name) + ".");
    if (!boxes.is_array() || boxes.size() != leaves->size()) {
      fail(std::string(name) + ".boxes: not the leaves of the tree (count)");
      continue;
    }
    for (std::size_t i = 0; i < boxes.size(); ++i) {
      const json& b = boxes[i];
      if (!b.is_array() || b.size() != 3 || b[0] != (*leaves)[i].verdict ||
          vector_of(b[1], "boxes", D) != (*leaves)[i].box.lo ||
          vector_of(b[2], "boxes", D) != (*leaves)[i].box.hi) {
        fail(std::string(name) + ".boxes[" + std::to_string(i) + "]: not the tree's leaf " +
             box_text((*leaves)[i].box));
      }
    }
  }
  for (int k = 0; k < M.m; ++k) {
    if (ch.root.lo(3 + k) != plo(k) || ch.root.hi(3 + k) != phi(k))
      fail("shell.root: its parameter part is not the parameter box");
    if (ch.local_root.lo(3 + k) != plo(k) || ch.local_root.hi(3 + k) != phi(k))
      fail("local.root: its parameter part is not the parameter box");
  }
  for (int i = 0; i < 3; ++i) {
    if (!(ch.root.lo(i) <= ch.local_root.lo(i) && ch.local_root.hi(i) <= ch.root.hi(i)))
      fail("local.root: H is not inside the shell root");
    if (!(ch.local_root.lo(i) <= M.c.x_desired(i) && M.c.x_desired(i) <= ch.local_root.hi(i)))
      fail("local.root: the equilibrium x_d is not in H");
  }
  // The local leaves prove sym(P J) < 0 on every box that meets {V <= eps} (the others are
  // outside leaves, V > eps): that set is convex and holds x_d, so V itself decreases on it when
  // V's centre is x_d (exactly, as the certifier sets it) and the set lies in H (V > eps on
  // every face of H; the set is convex and x_d lies in H).
  if (ch.M.center != M.c.x_desired) fail("candidate.center: not the desired plane x_d");
  for (int i = 0; i < 3; ++i)
    for (const double at : {ch.local_root.lo(i), ch.local_root.hi(i)}) {
      CBox face = ch.local_root;
      face.lo(i) = face.hi(i) = at;
      if (!ch.exceeds_eps(face, 0)) fail("local.root: V > eps on the faces of H not proved");
    }
  for (const Leaf& l : shell)
    if (ch.touches_boundary(l.box) && l.verdict != "outside")
      fail("shell: a " + l.verdict + " leaf touches the root's boundary: " + box_text(l.box));
  for (const Leaf& l : local)
    if (l.verdict != "local" && l.verdict != "outside")
      fail("local: a leaf is '" + l.verdict + "', not local or outside");

  // Every leaf's claim, in parallel.
  std::vector<const Leaf*> all;
  std::vector<const CBox*> scale;
  for (const Leaf& l : shell) all.push_back(&l), scale.push_back(&ch.root);
  for (const Leaf& l : local) all.push_back(&l), scale.push_back(&ch.local_root);
  res.shell_leaves = long(shell.size());
  res.local_leaves = long(local.size());
  std::mutex mutex;
  std::atomic<long> done{0};
  const long total = long(all.size());
  if (options.threads > 0) {
#ifdef _OPENMP
    omp_set_num_threads(options.threads);
#endif
  }
  std::atomic<bool> stop{options.stop_at_first_failure && res.failed > 0};
#pragma omp parallel for schedule(dynamic, 16)
  for (long i = 0; i < total; ++i) {
    if (stop) continue;
    const bool local_leaf = i >= res.shell_leaves;
    const std::string verdict = local_leaf && all[i]->verdict == "outside"
                                    ? "outside the local level set"
                                    : all[i]->verdict;
    const std::string why = ch.check(all[i]->box, verdict, *scale[i], 0);
    if (!why.empty() && options.stop_at_first_failure) stop = true;
    const long n = ++done;
    std::lock_guard<std::mutex> lock(mutex);
    if (!why.empty())
      fail(std::string(i < res.shell_leaves ? "shell" : "local") + " leaf " +
           std::to_string(i < res.shell_leaves ? i : i - res.shell_leaves) + " (" +
           all[i]->verdict + ") " + box_text(all[i]->box) + ": " + why);
    if (options.progress && (n % 20000 == 0 || n == total))
      std::cerr << "check-certificate: " << n << "/" << total << " leaves\n";
  }
  res.evaluations = ch.evaluations;
  res.ok = res.failed == 0;
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace slvs
