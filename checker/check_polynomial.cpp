// The checker's polynomial system (check_systems.hpp): f and df/dx in MPFI, natural and
// mean-value forms; the oracle in long double.
#include <slvs/checker/check_systems.hpp>

#include <cmath>
#include <stdexcept>

#include <slvs/verify/polynomial_field.hpp>

namespace slvs::inline checker::detail {
namespace {

// x^e with squares where the exponent halves (tighter than repeated products).
MI power(const MI& x, int e) {
  MI result(1.0), base = x;
  while (e > 0) {
    if (e & 1) result *= base;
    e >>= 1;
    if (e) base = square(base);
  }
  return result;
}

class PolynomialChecked final : public CheckedSystem {
 public:
  PolynomialChecked(PolynomialField field, Quadratic V) : f_(std::move(field)), V_(std::move(V)) {}

  int states() const override { return f_.states; }
  int parameters() const override { return 0; }
  Eigen::VectorXd equilibrium() const override { return V_.center; }
  int methods() const override { return 2; }

  Enclosure enclose(const CBox& z, int method, bool want_vdot, bool want_jacobian) override {
    const int n = states();
    Enclosure out;
    clear_mpfi_undefined();
    VecI x(n);
    for (int i = 0; i < n; ++i) x(i) = z[i];
    const VecI natural = value(x);
    const MatI J = jacobian(x);
    out.f = natural;
    if (method == 1) {  // mean-value forms f(z_c) + J(Z) (Z - z_c), intersected
      const Eigen::VectorXd zc = z.mid();
      VecI xc(n);
      for (int i = 0; i < n; ++i) xc(i) = MI(zc(i));
      const VecI fc = value(xc);
      for (int i = 0; i < n; ++i) {
        MI s = fc(i);
        for (int k = 0; k < n; ++k) s += J(i, k) * (z[k] - MI(zc(k)));
        const double lo = std::max(s.lower(), natural(i).lower());
        const double hi = std::min(s.upper(), natural(i).upper());
        if (lo <= hi) out.f(i) = MI(lo, hi);
      }
      if (want_vdot) {
        // g = 2 d' P f, grad g = 2 P f + 2 J' P d (d = x - x*), around z_c.
        VecI d(n), dc(n);
        for (int i = 0; i < n; ++i)
          d(i) = z[i] - MI(V_.center(i)), dc(i) = xc(i) - MI(V_.center(i));
        MI g(0.0);
        for (int i = 0; i < n; ++i)
          for (int j = 0; j < n; ++j) g += MI(2.0 * V_.P(i, j)) * dc(j) * fc(i);
        for (int k = 0; k < n; ++k) {
          MI grad(0.0);
          for (int j = 0; j < n; ++j) grad += MI(2.0 * V_.P(k, j)) * natural(j);
          for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j) grad += MI(2.0 * V_.P(i, j)) * d(j) * J(i, k);
          g += grad * (z[k] - MI(zc(k)));
        }
        const MI nat = quadratic_Vdot(V_, z, natural);
        const double lo = std::max(g.lower(), nat.lower()), hi = std::min(g.upper(), nat.upper());
        out.Vdot = lo <= hi ? MI(lo, hi) : nat;
      }
    } else if (want_vdot) {
      out.Vdot = quadratic_Vdot(V_, z, natural);
    }
    if (want_jacobian) out.J = J;
    out.valid = true;  // no validity condition
    out.defined = !mpfi_undefined();
    return out;
  }

  // The same polynomial in long double, term by term; each term's rounding is below
  // (e + 2) 2^-63 of its size, so 1e-15 of the sum of |terms| (plus a floor) bounds the error.
  Sample sample(const Eigen::VectorXd& z) override {
    Sample s;
    s.defined = s.valid = true;
    s.f.resize(states());
    long double scale = 0.0L;
    for (int i = 0; i < states(); ++i) {
      long double sum = 0.0L;
      for (const PolynomialTerm& t : f_.components[i]) {
        long double term = t.coefficient;
        for (int j = 0; j < states(); ++j) term *= std::pow((long double)z(j), t.exponents[j]);
        sum += term;
        scale += std::fabs(term);
      }
      s.f(i) = double(sum);
    }
    s.tolerance = double(1e-15L * scale) + 1e-300;
    return s;
  }

  std::vector<std::string> check_equilibrium(const std::vector<CBox>&) override {
    clear_mpfi_undefined();
    VecI xc(states());
    for (int i = 0; i < states(); ++i) xc(i) = MI(V_.center(i));
    const VecI f = value(xc);
    for (int i = 0; i < states(); ++i)
      if (!(f(i).lower() == 0.0 && f(i).upper() == 0.0) || mpfi_undefined())
        return {"f(center) = 0 not proved exactly (component " + std::to_string(i) + ")"};
    return {};
  }

 private:
  VecI value(const VecI& x) const {
    VecI f(states());
    for (int i = 0; i < states(); ++i) {
      MI sum(0.0);
      for (const PolynomialTerm& t : f_.components[i]) {
        MI term(t.coefficient);
        for (int j = 0; j < states(); ++j)
          if (t.exponents[j] > 0) term = term * power(x(j), t.exponents[j]);
        sum += term;
      }
      f(i) = sum;
    }
    return f;
  }

  MatI jacobian(const VecI& x) const {
    const int n = states();
    MatI J(n, n);
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < n; ++k) {
        MI sum(0.0);
        for (const PolynomialTerm& t : f_.components[i]) {
          if (t.exponents[k] == 0) continue;
          MI term(t.coefficient * t.exponents[k]);
          for (int j = 0; j < n; ++j) {
            const int e = t.exponents[j] - (j == k ? 1 : 0);
            if (e > 0) term = term * power(x(j), e);
          }
          sum += term;
        }
        J(i, k) = sum;
      }
    return J;
  }

  PolynomialField f_;
  Quadratic V_;
};

}  // namespace

std::unique_ptr<CheckedSystem> make_polynomial_system(const json& j, CBox& parameter_box) {
  const json& system = field(j, "system", "");
  PolynomialField pf;
  try {
    pf = polynomial_field_from_json(system);
  } catch (const std::runtime_error& e) {
    bad(e.what());
  }
  const json& params = field(j, "parameters", "");
  if (!params.is_array() || !params.empty()) bad("parameters: a polynomial system has none");
  parameter_box.lo.resize(0), parameter_box.hi.resize(0);
  const int n = pf.states;
  const json& cand = field(j, "candidate", "");
  Quadratic V{matrix_of(field(cand, "P", "candidate."), "candidate.P", n, n),
              vector_of(field(cand, "center", "candidate."), "candidate.center", n)};
  return std::make_unique<PolynomialChecked>(std::move(pf), std::move(V));
}

}  // namespace slvs::inline checker::detail
