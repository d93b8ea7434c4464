// The checker's common part (check_common.hpp): reading, V, positive definiteness, claims.
#include <slvs/checker/check_common.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <map>
#include <mutex>
#include <stdexcept>
#include <type_traits>
#ifdef _OPENMP
#include <omp.h>
#endif

namespace slvs::inline checker::detail {

void bad(const std::string& what) {
  throw std::runtime_error("certificate: " + what);
}

const json& field(const json& j, const char* key, const std::string& where) {
  if (!j.is_object() || !j.contains(key)) bad(where + key + ": missing");
  return j.at(key);
}

double number(const json& j, const std::string& name) {
  if (!j.is_number()) bad(name + ": expected a number");
  const double v = j.get<double>();
  if (!std::isfinite(v)) bad(name + ": not a finite number");
  return v;
}

Eigen::VectorXd vector_of(const json& j, const std::string& name, int n) {
  if (!j.is_array() || (n >= 0 && int(j.size()) != n))
    bad(name + ": expected an array" + (n >= 0 ? " of " + std::to_string(n) + " numbers" : ""));
  Eigen::VectorXd v(j.size());
  for (std::size_t i = 0; i < j.size(); ++i) v(i) = number(j[i], name);
  return v;
}

Eigen::MatrixXd matrix_of(const json& j, const std::string& name, int rows, int cols) {
  if (!j.is_array() || int(j.size()) != rows)
    bad(name + ": expected " + std::to_string(rows) + " rows");
  Eigen::MatrixXd M(rows, cols);
  for (int i = 0; i < rows; ++i) M.row(i) = vector_of(j[i], name, cols).transpose();
  return M;
}

Eigen::VectorXd CBox::mid() const {
  Eigen::VectorXd c(dim());
  for (int k = 0; k < dim(); ++k) c(k) = MI(lo(k), hi(k)).mid();
  return c;
}

std::string box_text(const CBox& b) {
  std::string s = "[";
  char buf[64];
  for (int k = 0; k < b.dim(); ++k) {
    std::snprintf(buf, sizeof buf, "%s%.6g:%.6g", k ? ", " : "", b.lo(k), b.hi(k));
    s += buf;
  }
  return s + "]";
}

std::optional<ShellVerdict> parse_shell_verdict(const std::string& text) {
  if (text == "outside") return ShellVerdict::kOutside;
  if (text == "inner") return ShellVerdict::kInner;
  if (text == "decrease") return ShellVerdict::kDecrease;
  return std::nullopt;
}

std::optional<LocalVerdict> parse_local_verdict(const std::string& text) {
  if (text == "local") return LocalVerdict::kLocal;
  if (text == "outside") return LocalVerdict::kOutside;
  return std::nullopt;
}

ReadTree read_tree(const json& t, const std::string& name, int D) {
  ReadTree out;
  const json& r = field(t, "root", name + ".");
  out.root.lo = vector_of(field(r, "lower", name + ".root."), name + ".root.lower", D);
  out.root.hi = vector_of(field(r, "upper", name + ".root."), name + ".root.upper", D);
  for (int k = 0; k < D; ++k)
    if (!(out.root.lo(k) <= out.root.hi(k))) bad(name + ".root: lower above upper");
  const json& nodes = field(t, "tree", name + ".");
  if (!nodes.is_array()) bad(name + ".tree: expected an array");
  std::vector<CBox> stack{out.root};
  std::size_t i = 0;
  while (!stack.empty()) {
    if (i >= nodes.size()) bad(name + ".tree: truncated");
    CBox b = stack.back();
    stack.pop_back();
    const json& n = nodes[i++];
    if (n.is_string()) {
      out.leaves.push_back({b, n.get<std::string>()});
      continue;
    }
    if (!n.is_array() || n.size() != 2 || !n[0].is_number_integer())
      bad(name + ".tree: node " + std::to_string(i - 1) + " is neither a verdict nor [dim, value]");
    const long d = n[0].get<long>();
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
  const json& boxes = field(t, "boxes", name + ".");
  if (!boxes.is_array() || boxes.size() != out.leaves.size()) {
    out.failures.push_back(name + ".boxes: not the leaves of the tree (count)");
    return out;
  }
  for (std::size_t k = 0; k < boxes.size(); ++k) {
    const json& b = boxes[k];
    const TreeLeaf& leaf = out.leaves[k];
    if (!b.is_array() || b.size() != 3 || !b[0].is_string() || b[0] != leaf.verdict ||
        vector_of(b[1], name + ".boxes", D) != leaf.box.lo ||
        vector_of(b[2], name + ".boxes", D) != leaf.box.hi)
      out.failures.push_back(name + ".boxes[" + std::to_string(k) + "]: not the tree's leaf " +
                             box_text(leaf.box));
  }
  return out;
}

MI quadratic_V(const Quadratic& V, const CBox& z) {
  const int n = int(V.center.size());
  VecI d(n), dc(n), Pd(n);
  Eigen::VectorXd zc(n);
  for (int i = 0; i < n; ++i) {
    zc(i) = z[i].mid();
    d(i) = z[i] - MI(V.center(i));
    dc(i) = MI(zc(i)) - MI(V.center(i));
  }
  MI natural(0.0), vc(0.0), slope(0.0);
  for (int i = 0; i < n; ++i) {
    Pd(i) = MI(0.0);
    for (int j = 0; j < n; ++j) {
      natural += MI(V.P(i, j)) * d(i) * d(j);
      vc += MI(V.P(i, j)) * dc(i) * dc(j);
      Pd(i) += MI(V.P(i, j)) * d(j);
    }
  }
  for (int i = 0; i < n; ++i) slope += MI(2.0) * Pd(i) * (z[i] - MI(zc(i)));
  const MI mv = vc + slope;
  const double lo = std::max(natural.lower(), mv.lower()),
               hi = std::min(natural.upper(), mv.upper());
  MI v = lo <= hi ? MI(lo, hi) : natural;
  // P is checked positive definite, so V >= 0.
  if (v.lower() < 0.0) v = MI(0.0, std::max(0.0, v.upper()));
  return v;
}

MI quadratic_Vdot(const Quadratic& V, const CBox& z, const VecI& f) {
  const int n = int(V.center.size());
  MI out(0.0);
  for (int i = 0; i < n; ++i) {
    MI Pd(0.0);
    for (int j = 0; j < n; ++j) Pd += MI(V.P(i, j)) * (z[j] - MI(V.center(j)));
    out += MI(2.0) * Pd * f(i);
  }
  return out;
}

MatI negated_symmetric_part(const Eigen::MatrixXd& P, const MatI& J) {
  const int n = int(P.rows());
  MatI S(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      MI pj(0.0), pi(0.0);
      for (int k = 0; k < n; ++k) {
        pj += MI(P(i, k)) * J(k, j);
        pi += MI(P(j, k)) * J(k, i);
      }
      S(i, j) = -(pj + pi) * MI(0.5);
    }
  return S;
}

namespace {

// The interval Cholesky factorisation of S runs with positive pivots (then every symmetric
// matrix in S is positive definite).
bool cholesky_ok(MatI S) {
  const int n = int(S.rows());
  for (int j = 0; j < n; ++j) {
    MI s = S(j, j);
    for (int k = 0; k < j; ++k) s -= square(S(j, k));
    if (!(s.lower() > 0.0)) return false;
    S(j, j) = sqrt(s);
    for (int i = j + 1; i < n; ++i) {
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
bool rohn_ok(const MatI& S) {
  const int n = int(S.rows());
  Eigen::VectorXd d(n);
  for (int i = 0; i < n; ++i) {
    const double m = S(i, i).mid();
    if (!(m > 0.0)) return false;
    d(i) = 1.0 / std::sqrt(m);
  }
  MatI C(n, n);
  Eigen::MatrixXd R(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const MI t = S(i, j) * MI(d(i)) * MI(d(j));
      const double c = t.mid();
      C(i, j) = MI(c);
      R(i, j) = hull(MI(t.upper()) - MI(c), MI(c) - MI(t.lower())).upper();
    }
  Eigen::VectorXd v = Eigen::VectorXd::Ones(n);
  for (int it = 0; it < 10; ++it) v = (R * v + Eigen::VectorXd::Constant(n, 1e-12)).normalized();
  MI rho(0.0);
  for (int i = 0; i < n; ++i) {
    MI row(0.0);
    for (int j = 0; j < n; ++j) row += MI(R(i, j)) * MI(v(j));
    rho = MI(std::max(rho.upper(), (row / MI(v(i))).upper()));
  }
  for (int i = 0; i < n; ++i) C(i, i) = C(i, i) - MI(rho.upper());
  return cholesky_ok(C);
}

}  // namespace

bool positive_definite(const MatI& S) {
  if (rohn_ok(S)) return true;
  const int n = int(S.rows());
  MatI C(n, n);
  MI r2(0.0);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double c = S(i, j).mid();
      const MI r = hull(MI(S(i, j).upper()) - MI(c), MI(c) - MI(S(i, j).lower()));
      C(i, j) = MI(c);
      r2 += square(MI(r.upper()));
    }
  const double shift = sqrt(r2).upper();
  for (int i = 0; i < n; ++i) C(i, i) = C(i, i) - MI(shift);
  return cholesky_ok(C) || cholesky_ok(S);
}

std::string rounding_self_test() {
  const MI third = MI(1.0) / MI(3.0);
  if (!(third.lower() < third.upper()) || !(third.lower() < 1.0 / 3.0 + 1e-15))
    return "MPFI does not enclose 1/3 strictly (directed rounding not honoured)";
  const MI one = third * MI(3.0);
  if (!(one.lower() < 1.0 && one.upper() > 1.0))
    return "MPFI does not enclose (1/3) * 3 around 1 (directed rounding not honoured)";
  return "";
}

namespace {

// A pseudo-random number in [0, 1) from a leaf's index and a counter (splitmix64): the samples
// are the same for any thread count.
double unit_hash(std::uint64_t a, std::uint64_t b) {
  std::uint64_t z = a * 0x9E3779B97F4A7C15ull + b + 0x632BE59BD9B4E5Dull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return double(z >> 11) * 0x1.0p-53;
}

class ClaimChecker {
 public:
  ClaimChecker(CheckedSystem& system, Quadratic V, double c, double eps, CBox root, CBox local_root,
               const CheckOptions& options)
      : sys_(system),
        V_(std::move(V)),
        c_(c),
        eps_(eps),
        root_(std::move(root)),
        H_(std::move(local_root)),
        opt_(options),
        n_(system.states()) {}

  bool in_H(const CBox& b) const {
    for (int i = 0; i < n_; ++i)
      if (!(H_.lo(i) <= b.lo(i) && b.hi(i) <= H_.hi(i))) return false;
    return true;
  }

  bool touches_boundary(const CBox& b) const {
    for (int i = 0; i < n_; ++i)
      if (b.lo(i) <= root_.lo(i) || b.hi(i) >= root_.hi(i)) return true;
    return false;
  }

  // V > eps on b (a face of H), bisecting the widest state dimension up to 10 levels.
  bool exceeds_eps(const CBox& b, int depth) const {
    if (quadratic_V(V_, b).lower() > eps_) return true;
    if (depth >= 10) return false;
    int d = 0;
    for (int k = 1; k < n_; ++k)
      if (b.hi(k) - b.lo(k) > b.hi(d) - b.lo(d)) d = k;
    const double mid = b.lo(d) + 0.5 * (b.hi(d) - b.lo(d));
    CBox lo = b, hi = b;
    lo.hi(d) = mid;
    hi.lo(d) = mid;
    return exceeds_eps(lo, depth + 1) && exceeds_eps(hi, depth + 1);
  }

  // The claim of a shell leaf on b; "" when it holds. `top` receives the enclosures computed.
  std::string shell_claim(const CBox& b, ShellVerdict v, std::vector<Enclosure>* top) {
    ++evaluations;
    const MI V = quadratic_V(V_, b);
    switch (v) {
      case ShellVerdict::kOutside:
        return V.lower() > c_ ? "" : "V > c not proved";
      case ShellVerdict::kInner:
        if (!in_H(b)) return "an inner box outside H";
        if (eps_ >= c_) return "";  // {V <= c} lies in {V <= eps}, which the local leaves prove
        return V.upper() < eps_ ? "" : "V < eps not proved";
      case ShellVerdict::kDecrease:
        break;
    }
    bool defined = false, valid = false, decreasing = false;
    for (int k = 0; k < sys_.methods() && !(valid && decreasing); ++k) {
      Enclosure e = sys_.enclose(b, k, true, false);
      if (e.defined) {
        defined = true;
        valid = valid || e.valid;
        decreasing = decreasing || opt_.skip_decrease_test || e.Vdot.upper() < 0.0;
      }
      if (top) top->push_back(std::move(e));
    }
    if (!defined) return "the loop is not defined over the box";
    if (!valid) return "a validity margin > 0 not proved";
    if (!decreasing) return "dV/dt < 0 not proved";
    if (!(V.lower() > eps_ || in_H(b))) return "V > eps not proved outside H";
    return "";
  }

  std::string local_claim(const CBox& b, LocalVerdict v, std::vector<Enclosure>* top) {
    ++evaluations;
    // A piece outside {V <= eps} needs nothing more: the local claim is about that set.
    if (quadratic_V(V_, b).lower() > eps_) return "";
    if (v == LocalVerdict::kOutside) return "V > eps not proved";
    bool defined = false, valid = false, definite = false;
    for (int k = 0; k < sys_.methods() && !(valid && definite); ++k) {
      Enclosure e = sys_.enclose(b, k, false, true);
      if (e.defined) {
        defined = true;
        valid = valid || e.valid;
        definite = definite || opt_.skip_definiteness_test ||
                   positive_definite(negated_symmetric_part(V_.P, e.J));
      }
      if (top) top->push_back(std::move(e));
    }
    if (!defined) return "the loop is not defined over the box";
    if (!valid) return "a validity margin > 0 not proved";
    if (!definite) return "sym(P J) negative definite not proved";
    return "";
  }

  // The claim on b, bisecting on failure (the states first; the parameters too for local
  // leaves, whose boxes the certifier makes large).
  template <class Verdict>
  std::string check(const CBox& b, Verdict v, const CBox& scale, int depth,
                    std::vector<Enclosure>* top) {
    constexpr bool local = std::is_same_v<Verdict, LocalVerdict>;
    std::string why;
    if constexpr (local)
      why = local_claim(b, v, top);
    else
      why = shell_claim(b, v, top);
    if (why.empty() || depth >= (local ? opt_.max_local_depth : opt_.max_depth)) return why;
    int d = -1;
    double best = 0.0;
    const int upto = local ? b.dim() : n_;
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
    const std::string a = check(lo, v, scale, depth + 1, nullptr);
    if (!a.empty()) return a;
    return check(hi, v, scale, depth + 1, nullptr);
  }

  // The oracle at points of b against the enclosures computed over all of b; "" when inside.
  std::string compare_samples(const CBox& b, long leaf_index, const std::vector<Enclosure>& top) {
    bool any = false, proved_valid = false;
    for (const Enclosure& e : top) {
      any = any || e.defined;
      proved_valid = proved_valid || (e.defined && e.valid);
    }
    if (!any) return "";
    // The parameters of a pseudo-random sample are one of 4 points of the leaf's parameter box
    // (drawn from the box's bounds, so that leaves of one parameter cell share them and the
    // oracle's system is built once per point), its states drawn from the leaf's index.
    std::uint64_t box_seed = 0x51ED270B27A3B5C1ull;
    for (int j = n_; j < b.dim(); ++j) {
      std::uint64_t bits[2];
      std::memcpy(&bits[0], &b.lo(j), sizeof(double));
      std::memcpy(&bits[1], &b.hi(j), sizeof(double));
      box_seed = std::uint64_t(unit_hash(box_seed ^ bits[0], bits[1]) * 0x1.0p63);
    }
    for (int k = 0; k < std::max(0, opt_.samples_per_leaf); ++k) {
      Eigen::VectorXd z = b.mid();
      if (k > 0) {
        const std::uint64_t which =
            std::uint64_t(unit_hash(std::uint64_t(leaf_index), std::uint64_t(k)) * 4.0);
        for (int i = 0; i < b.dim(); ++i) {
          const double u = i < n_ ? unit_hash(std::uint64_t(leaf_index), std::uint64_t(k * 64 + i))
                                  : unit_hash(box_seed + which, std::uint64_t(i));
          z(i) = b.lo(i) + u * (b.hi(i) - b.lo(i));
        }
      }
      const Sample s = sys_.sample(z);
      ++samples;
      char at[96];
      std::snprintf(at, sizeof at, "sample %d", k);
      if (!s.defined) {
        if (proved_valid)
          return std::string(at) + ": the oracle finds the loop undefined (" + s.why +
                 ") in a box proved valid";
        continue;
      }
      if (proved_valid && !s.valid)
        return std::string(at) + ": the oracle finds a spot invalid in a box proved valid";
      for (std::size_t m = 0; m < top.size(); ++m) {
        const Enclosure& e = top[m];
        if (!e.defined) continue;
        for (int i = 0; i < n_; ++i) {
          const double lo = e.f(i).lower() - s.tolerance, hi = e.f(i).upper() + s.tolerance;
          if (!(lo <= s.f(i) && s.f(i) <= hi)) {
            char buf[512];
            std::snprintf(buf, sizeof buf,
                          "%s: the oracle's f_%d = %.17g lies outside method %zu's enclosure "
                          "[%.17g, %.17g] (tolerance %.3g)",
                          at, i, s.f(i), m, e.f(i).lower(), e.f(i).upper(), s.tolerance);
            return buf;
          }
        }
      }
    }
    return "";
  }

  std::atomic<long> evaluations{0}, samples{0};

 private:
  CheckedSystem& sys_;
  Quadratic V_;
  double c_, eps_;
  CBox root_, H_;
  const CheckOptions& opt_;
  int n_;
};

}  // namespace

CheckResult check_claims(CheckedSystem& sys, const json& j, const CBox& pbox,
                         const CheckOptions& options) {
  CheckResult res;
  const int n = sys.states(), m = sys.parameters(), D = n + m;
  auto fail = [&](const std::string& why) {
    ++res.failed;
    if (int(res.failures.size()) < options.max_failures) res.failures.push_back(why);
  };
  // The candidate and the levels.
  const json& cand = field(j, "candidate", "");
  if (!field(cand, "kind", "candidate.").is_string() || cand["kind"] != "quadratic")
    bad("candidate.kind: only the quadratic candidate can be checked");
  Quadratic V{matrix_of(field(cand, "P", "candidate."), "candidate.P", n, n),
              vector_of(field(cand, "center", "candidate."), "candidate.center", n)};
  if (!(V.P - V.P.transpose()).isZero(0.0)) fail("candidate.P: not symmetric");
  {
    MatI Pi(n, n);
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b) Pi(a, b) = MI(V.P(a, b));
    if (!positive_definite(Pi)) fail("candidate.P: not positive definite");
  }
  const double c = number(field(j, "level", ""), "level");
  const double eps = number(field(j, "eps", ""), "eps");
  if (!(c > 0.0 && eps > 0.0)) fail("level, eps: expected level > 0 and eps > 0");
  const Eigen::VectorXd xs = sys.equilibrium();
  if (V.center != xs) fail("candidate.center: not the system's equilibrium x*");

  // The trees and their structure.
  const ReadTree shell = read_tree(field(j, "shell", ""), "shell", D);
  const ReadTree local = read_tree(field(j, "local", ""), "local", D);
  for (const ReadTree* t : {&shell, &local})
    for (const std::string& f : t->failures) fail(f);
  for (int k = 0; k < m; ++k) {
    if (shell.root.lo(n + k) != pbox.lo(k) || shell.root.hi(n + k) != pbox.hi(k))
      fail("shell.root: its parameter part is not the parameter box");
    if (local.root.lo(n + k) != pbox.lo(k) || local.root.hi(n + k) != pbox.hi(k))
      fail("local.root: its parameter part is not the parameter box");
  }
  for (int i = 0; i < n; ++i) {
    if (!(shell.root.lo(i) <= local.root.lo(i) && local.root.hi(i) <= shell.root.hi(i)))
      fail("local.root: H is not inside the shell root");
    if (!(local.root.lo(i) <= xs(i) && xs(i) <= local.root.hi(i)))
      fail("local.root: the equilibrium x* is not in H");
  }
  ClaimChecker ch(sys, V, c, eps, shell.root, local.root, options);
  // {V <= eps} is convex and holds x*; V > eps on the faces of H puts it inside H.
  for (int i = 0; i < n; ++i)
    for (const double at : {local.root.lo(i), local.root.hi(i)}) {
      CBox face = local.root;
      face.lo(i) = face.hi(i) = at;
      if (!ch.exceeds_eps(face, 0)) fail("local.root: V > eps on the faces of H not proved");
    }
  std::vector<ShellVerdict> shell_verdicts;
  for (std::size_t i = 0; i < shell.leaves.size(); ++i) {
    const TreeLeaf& l = shell.leaves[i];
    const std::optional<ShellVerdict> v = parse_shell_verdict(l.verdict);
    if (!v) {
      fail("shell leaf " + std::to_string(i) + ": verdict '" + l.verdict +
           "' is not outside, inner or decrease");
      shell_verdicts.push_back(ShellVerdict::kOutside);  // (the certificate is rejected)
      continue;
    }
    shell_verdicts.push_back(*v);
    if (*v != ShellVerdict::kOutside && ch.touches_boundary(l.box))
      fail("shell: a " + l.verdict + " leaf touches the root's boundary: " + box_text(l.box));
  }
  std::vector<LocalVerdict> local_verdicts;
  for (std::size_t i = 0; i < local.leaves.size(); ++i) {
    const std::optional<LocalVerdict> v = parse_local_verdict(local.leaves[i].verdict);
    if (!v) {
      fail("local leaf " + std::to_string(i) + ": verdict '" + local.leaves[i].verdict +
           "' is not local or outside");
      local_verdicts.push_back(LocalVerdict::kOutside);
      continue;
    }
    local_verdicts.push_back(*v);
  }
  if (options.stop_at_first_failure && res.failed > 0) return res;

  // The equilibrium over the local tree's parameter boxes.
  {
    std::map<std::vector<double>, CBox> cells;
    for (const TreeLeaf& l : local.leaves) {
      CBox p{l.box.lo.tail(m), l.box.hi.tail(m)};
      std::vector<double> key(p.lo.data(), p.lo.data() + m);
      key.insert(key.end(), p.hi.data(), p.hi.data() + m);
      cells.emplace(std::move(key), std::move(p));
    }
    std::vector<CBox> boxes;
    for (auto& [key, box] : cells) boxes.push_back(box);
    if (boxes.empty()) boxes.push_back(pbox);
    for (const std::string& f : sys.check_equilibrium(boxes)) fail("equilibrium: " + f);
  }

  // Every leaf's claim and samples, in parallel; rounding checked on each thread first.
  const long ns = long(shell.leaves.size()), total = ns + long(local.leaves.size());
  res.shell_leaves = ns;
  res.local_leaves = long(local.leaves.size());
  if (options.threads > 0) {
#ifdef _OPENMP
    omp_set_num_threads(options.threads);
#endif
  }
  std::mutex mutex;
  std::atomic<long> done{0};
  std::atomic<bool> stop{options.stop_at_first_failure && res.failed > 0};
#pragma omp parallel
  {
    const std::string rounding = rounding_self_test();
    if (!rounding.empty()) {
      std::lock_guard<std::mutex> lock(mutex);
      fail("rounding: " + rounding + "; nothing is proved on this thread");
      stop = true;
    }
#pragma omp for schedule(dynamic, 16)
    for (long i = 0; i < total; ++i) {
      if (stop) continue;
      const bool is_local = i >= ns;
      const TreeLeaf& leaf = is_local ? local.leaves[i - ns] : shell.leaves[i];
      std::vector<Enclosure> top;
      std::string why = is_local ? ch.check(leaf.box, local_verdicts[i - ns], local.root, 0, &top)
                                 : ch.check(leaf.box, shell_verdicts[i], shell.root, 0, &top);
      if (why.empty()) why = ch.compare_samples(leaf.box, i, top);
      if (!why.empty() && options.stop_at_first_failure) stop = true;
      const long k = ++done;
      std::lock_guard<std::mutex> lock(mutex);
      if (!why.empty())
        fail(std::string(is_local ? "local" : "shell") + " leaf " +
             std::to_string(is_local ? i - ns : i) + " (" + leaf.verdict + ") " +
             box_text(leaf.box) + ": " + why);
      if (options.progress && (k % 20000 == 0 || k == total))
        std::cerr << "check-certificate: " << k << "/" << total << " leaves\n";
    }
  }
  res.evaluations = ch.evaluations;
  res.samples = ch.samples;
  res.ok = res.failed == 0;
  return res;
}

CBox read_parameter_box(const json& params, const std::string& name,
                        std::vector<std::string>& keys) {
  if (!params.is_array()) bad(name + ": expected an array");
  keys.clear();
  const int m = int(params.size());
  CBox box{Eigen::VectorXd(m), Eigen::VectorXd(m)};
  for (int k = 0; k < m; ++k) {
    const std::string where = name + "[" + std::to_string(k) + "].";
    const json& key = field(params[k], "key", where);
    if (!key.is_string()) bad(where + "key: expected a string");
    keys.push_back(key.get<std::string>());
    box.lo(k) = number(field(params[k], "lower", where), where + "lower");
    box.hi(k) = number(field(params[k], "upper", where), where + "upper");
    if (!(box.lo(k) <= box.hi(k))) bad(where + "lower: above upper");
  }
  return box;
}

std::optional<CheckResult> unless_certified(const json& j) {
  const json& verdict = field(j, "verdict", "");
  if (!verdict.is_string()) bad("verdict: expected a string");
  if (verdict == "certified") return std::nullopt;
  CheckResult res;
  res.failed = 1;
  res.failures.push_back("verdict: '" + verdict.get<std::string>() + "', not certified");
  return res;
}

}  // namespace slvs::inline checker::detail
