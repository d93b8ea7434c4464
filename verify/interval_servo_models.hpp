// Taylor-model pieces of the planar loop shared by the certifier (interval_servo.cpp, models over
// FastInterval) and the independent checker (check_certificate.cpp, models over MPFI): the
// parameter-only stage over a parameter box, its lift to autodiff, and the slope form of e at
// the desired plane. Internal header of the analysis library.
//
// TM is a first-order model type over (x, p) (TaylorModel<kMaxDim, I>: symbols 0..2 the states,
// 3.. the parameters), TM2 a second-order one over p (TaylorModel2<kSlots, I>: symbols 0..m-1),
// both over the same interval type I = TM::FI.
#pragma once

#include <cmath>
#include <vector>

#include <slvs/verify/interval_servo_loop.hpp>
#include <slvs/verify/interval_taylor.hpp>

namespace slvs::inline verify::servo_loop {

// Stage A over the parameter box P (m intervals) as first-order models c + sum_j g_j t_j + r in
// the box's parameter symbols t_j = (p_j - m_j) / h_j (m_j, h_j those of TM::variable(P_j)):
// c and g_j are the value and the scaled derivatives at the midpoint (doubles: any affine part
// will do, the remainder is computed against it), and r is the hull over the K^m sub-boxes of P
// (K = subdivisions per parameter) of the range of u(p) - c - g . t on each, u a second-order
// model over the sub-box. The sub-boxes' remainders, cubic in their width, are K^3 times smaller
// than one model's over P; where one model over P would lose a pivot, its sub-boxes may not.
// params(v) maps m scalars (D8 or TM2) to LoopParams. Undefined operations set I's flag.
template <class TM, class TM2, class Params>
StageA<TM> subdivided_stage(const Constants& c, const Params& params,
                            const std::vector<typename TM::FI>& P, int subdivisions) {
  using I = typename TM::FI;
  const int M = int(P.size());
  std::vector<TM2> whole_symbols;
  for (int j = 0; j < M; ++j) whole_symbols.push_back(TM2::variable(P[j], j));
  // The affine part at the midpoint.
  std::vector<D8> pd;
  for (int j = 0; j < M; ++j) pd.push_back(D8(whole_symbols[j].c.mid(), kMaxDim, 3 + j));
  StageA<D8> A0 = stage_a<D8>(c, params(pd));
  StageA<TM> out;  // the shape of A0
  out.s_star.resize(A0.s_star.size());
  out.L_star.resize(A0.L_star.rows(), 6);
  out.G.resize(A0.G.rows(), A0.G.cols());
  for (std::size_t i = 0; i < A0.margins.value.size(); ++i)
    out.margins.add(TM(0.0), A0.margins.scale[i]);
  const std::vector<D8*> affine = stage_scalars(A0);
  const std::vector<TM*> result = stage_scalars(out);
  for (std::size_t i = 0; i < result.size(); ++i) {
    TM u;
    u.c = I(affine[i]->value());
    for (int j = 0; j < M; ++j)
      u.g[3 + j] = I(affine[i]->derivatives()(3 + j) * whole_symbols[j].g[j].upper());
    if (!std::isfinite(u.c.lower())) taylor_detail::mark_undefined<I>("stage: non-finite midpoint");
    for (int j = 0; j < M; ++j)
      if (!std::isfinite(u.g[3 + j].lower()))
        taylor_detail::mark_undefined<I>("stage: non-finite midpoint derivative");
    u.r = I(0.0);
    *result[i] = u;
  }
  // The remainder, sub-box by sub-box.
  const int K = std::max(1, subdivisions);
  std::vector<std::vector<double>> cuts(M);
  for (int j = 0; j < M; ++j) {
    cuts[j].push_back(P[j].lower());
    for (int i = 1; i < K; ++i)
      cuts[j].push_back(P[j].lower() + (P[j].upper() - P[j].lower()) * double(i) / K);
    cuts[j].push_back(P[j].upper());
  }
  long count = 1;
  for (int j = 0; j < M; ++j) count *= K;
  std::vector<bool> first(result.size(), true);
  for (long s = 0; s < count; ++s) {
    std::vector<TM2> sub, t;
    long rest = s;
    for (int j = 0; j < M; ++j) {
      const int i = int(rest % K);
      rest /= K;
      sub.push_back(TM2::variable(I(cuts[j][i], cuts[j][i + 1]), j));
      // t_j of the whole box as a model over the sub-box.
      const I h = whole_symbols[j].g[j];
      t.push_back(h.upper() > 0.0 ? (sub[j] - TM2(whole_symbols[j].c)) / TM2(h) : TM2(0.0));
    }
    StageA<TM2> S = stage_a<TM2>(c, params(sub));
    const std::vector<TM2*> part = stage_scalars(S);
    for (std::size_t i = 0; i < result.size(); ++i) {
      TM2 d = *part[i] - TM2(result[i]->c);
      for (int j = 0; j < M; ++j) d -= TM2(result[i]->g[3 + j]) * t[j];
      const I R = d.range();
      result[i]->r = first[i] ? R : hull(result[i]->r, R);
      first[i] = false;
    }
  }
  return out;
}

// Stage A with every scalar converted to U (U(v): a constant of the autodiff over models).
template <class U, class T>
StageA<U> lift_stage(const StageA<T>& A) {
  StageA<U> out;
  auto lift = [](const T& v) { return U(v); };
  out.s_star = A.s_star.unaryExpr(lift);
  out.a_star = lift(A.a_star);
  out.L_star = A.L_star.unaryExpr(lift);
  out.G = A.G.unaryExpr(lift);
  out.gain = lift(A.gain);
  for (std::size_t i = 0; i < A.margins.value.size(); ++i)
    out.margins.add(lift(A.margins.value[i]), A.margins.scale[i]);
  return out;
}

// With s* taught, e(x_d; p) = 0 for every p, so e(x; p) = sum_k d_k e(xi; p) (x_k - x_d,k),
// xi on the segment [x_d, x] (the same p). s_over_hull: the features over hull(X, x_d) x P as
// autodiff (d/dx) over models whose state symbols are the hull's; xt: the models of X. Each
// coefficient's state terms (symbols of the hull, not of X) go into its remainder, its parameter
// terms stay (the same symbols as the box's), so that e keeps its first-order dependence on p.
template <class TM, class AD>
std::vector<TM> slope_form_at_desired(const Constants& c, const VecX<AD>& s_over_hull,
                                      const Vec3<TM>& xt) {
  using I = typename TM::FI;
  std::vector<TM> out;
  for (int i = 0; i < s_over_hull.size(); ++i) {
    TM acc(0.0);
    for (int k = 0; k < 3; ++k) {
      TM d =
          s_over_hull(i).derivatives().size() > k ? TM(s_over_hull(i).derivatives()(k)) : TM(0.0);
      I state_part(0.0);
      for (int j = 0; j < 3; ++j) {
        state_part += I(d.g[j].mag());
        d.g[j] = I(0.0);
      }
      d.r += I(-state_part.upper(), state_part.upper());
      acc += d * (xt(k) - TM(c.x_desired(k)));
    }
    out.push_back(acc);
  }
  return out;
}

}  // namespace slvs::inline verify::servo_loop
