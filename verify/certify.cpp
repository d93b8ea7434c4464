// Branch and bound certification (certify.hpp): certify() runs the phases of one certification
// (certify_search.hpp holds their machinery). Compiled with -frounding-math.
#include <slvs/verify/certify.hpp>

#include <algorithm>
#include <cmath>
#include <memory>
#include <queue>
#ifdef _OPENMP
#include <omp.h>
#endif
#include <string>

#include <slvs/verify/certify_search.hpp>

namespace slvs::inline verify {
namespace {

using namespace certify_detail;

// The level of the fractions of the ladder (CertifyOptions::ladder).
constexpr double kLadder[] = {0.1, 0.2, 0.3, 0.45, 0.6, 0.75, 0.9};

// One certification: the state the phases share. Every phase writes into res_; finish() stamps
// the verdict, the total time and the work and returns a copy.
class CertifyRun {
 public:
  CertifyRun(CertificationProblem& problem, const CertifyOptions& opt)
      : problem_(problem),
        opt_(opt),
        t0_(Clock::now()),
        n_(problem.state_dim()),
        m_(problem.param_dim()),
        P_(problem.param_box()),
        s_(opt.safety) {}

  CertifyResult run();

 private:
  struct Evaluated;  // a shell box's enclosures, computed on a worker
  class ShellSearch;

  void make_workers();
  std::string rounding_failure();
  void falsify();
  std::optional<CertifyResult> choose_level();
  void partition_cells();
  bool local_ok(double e, long budget);
  std::optional<CertifyResult> find_local_region();
  std::optional<CertifyResult> bisect_eps(double bad, long budget, double& good);
  void grow_eps(double& good);
  CertifyResult branch_and_bound(double c_run, bool fixed);
  CertifyResult ladder();
  CertifyResult finish(CertifyVerdict verdict, std::string detail);

  // A level fixed in advance (absolute or a fraction of the falsification bound): refused when
  // anything fails, and the local check's growth may use the whole budget.
  bool fixed_level() const { return opt_.level || opt_.level_fraction; }
  // Work spent: local boxes, shell boxes of every rung, in-search points.
  long work_used() const {
    return res_.stats.local_boxes + shell_work_before_ + res_.stats.shell_boxes +
           res_.stats.search_points;
  }
  // The refusal when the budget ends inside the local check.
  std::string local_budget_ended() const {
    return "the " + budget_name_ + " ended in the local stability check";
  }
  // The budget's currency: boxes with a work budget, else seconds.
  double cost_now() const { return by_work_ ? double(work_used()) : seconds_since(t0_); }
  bool out_of_time() {
    const double t = cost_now();
    local_timed_out_ = local_timed_out_ || t > budget_total_;
    return local_timed_out_ || t > try_deadline_;
  }

  CertificationProblem& problem_;
  const CertifyOptions& opt_;
  const Clock::time_point t0_;
  const int n_, m_;
  const Box P_;
  const double s_;
  CertifyResult res_;
  // The problem and its clones, one per thread.
  std::vector<CertificationProblem*> workers_;
  std::vector<std::unique_ptr<CertificationProblem>> clones_;
  // The budget: seconds, or with a work budget the boxes evaluated (deterministic).
  const bool by_work_ = opt_.work_budget > 0;
  const double budget_total_ = by_work_ ? double(opt_.work_budget) : opt_.budget_seconds;
  const std::string budget_name_ = by_work_ ? "work budget" : "time budget";
  long shell_work_before_ = 0;  // shell boxes of the rungs already run
  std::optional<Counterexample> dec_, val_;
  double c_ = 0.0;  // the starting level
  Box B_, root_;    // the level's box, and B x P
  Tree cells_;      // the parameter cells, at the top of both partitions
  bool level_set_ = false;
  int split_dims_ = -1;
  Tree local_tree_;
  Box H_;
  double eps_ = 0.0;
  double V_H_ = 0.0;
  bool local_timed_out_ = false;  // the budget ended inside the local check
  double try_deadline_ = kInf;    // a try of the eps growth ends here (in the budget's currency)
};

CertifyResult CertifyRun::finish(CertifyVerdict verdict, std::string detail) {
  res_.verdict = verdict;
  res_.detail = std::move(detail);
  res_.stats.seconds_total = seconds_since(t0_);
  res_.stats.work = work_used();
  return res_;
}

void CertifyRun::make_workers() {
  workers_ = {&problem_};
  int threads = opt_.threads;
#ifdef _OPENMP
  if (threads <= 0) threads = omp_get_max_threads();
#else
  threads = 1;
#endif
  for (int t = 1; t < threads; ++t) {
    std::unique_ptr<CertificationProblem> copy = problem_.clone();
    if (!copy) break;
    workers_.push_back(copy.get());
    clones_.push_back(std::move(copy));
  }
}

// Directed rounding, on every thread that will compute, before anything is proved: the first
// failure, "" when every thread passes.
std::string CertifyRun::rounding_failure() {
  std::vector<std::string> failures(workers_.size());
#ifdef _OPENMP
#pragma omp parallel for num_threads(int(workers_.size())) schedule(static, 1)
#endif
  for (int k = 0; k < int(workers_.size()); ++k) failures[k] = directed_rounding_self_test();
  for (const std::string& f : failures)
    if (!f.empty()) return f;
  return "";
}

// 1. Falsification: the smallest V of a counterexample bounds every certifiable level.
void CertifyRun::falsify() {
  {
    Falsifier fz(problem_, opt_, Box::concat(problem_.search_box(), P_));
    fz.run(dec_, val_);
  }
  res_.stats.seconds_falsification = seconds_since(t0_);
  res_.falsification_bound = kInf;
  if (dec_) res_.counterexamples.push_back(*dec_), res_.falsification_bound = dec_->V;
  if (val_)
    res_.counterexamples.push_back(*val_),
        res_.falsification_bound = std::min(res_.falsification_bound, val_->V);
}

// The starting level c: the fixed one, else just below the falsification bound (or the largest
// level whose box stays in the search box), capped by max_level. A refusal when a fixed level
// is not > 0 or holds a counterexample.
std::optional<CertifyResult> CertifyRun::choose_level() {
  if (opt_.level) {
    c_ = *opt_.level;
    if (!(c_ > 0.0)) return finish(CertifyVerdict::kRefused, "the level must be > 0");
    if (res_.falsification_bound <= c_)
      return finish(
          CertifyVerdict::kRefused,
          std::string("a counterexample (") +
              (dec_ && dec_->V <= c_ ? "dV/dt >= 0" : "invalid loop") +
              ") lies inside the level set, at V = " + std::to_string(res_.falsification_bound));
  } else {
    const double below = opt_.level_fraction ? *opt_.level_fraction : 1.0 - opt_.level_margin;
    if (std::isfinite(res_.falsification_bound)) {
      c_ = res_.falsification_bound * below;
    } else {
      // No counterexample: the largest level whose box stays inside the search box.
      const Box S = problem_.search_box();
      double lo = 0.0, hi = 1.0;
      while (S.contains(problem_.level_box(hi)) && hi < 1e12) hi *= 2.0;
      for (int k = 0; k < 60; ++k) {
        const double mid = 0.5 * (lo + hi);
        (S.contains(problem_.level_box(mid)) ? lo : hi) = mid;
      }
      c_ = opt_.level_fraction ? lo * *opt_.level_fraction : lo;
    }
    if (opt_.max_level > 0.0) c_ = std::min(c_, opt_.max_level);
  }
  res_.initial_level = c_;
  B_ = problem_.level_box(c_);
  root_ = Box::concat(B_, P_);
  return std::nullopt;
}

// The parameter cells, at the top of both partitions (bounded by max_parameter_cells; with a
// work budget never cut, so that it is deterministic).
void CertifyRun::partition_cells() {
  const auto t_cells = Clock::now();
  const bool report = opt_.progress && m_ > 0 && opt_.parameter_probes > 0;
  if (report) opt_.progress("partition of the parameters");
  cells_ = partition_parameters(workers_, B_, P_, c_, opt_, [&] {
    return !by_work_ && seconds_since(t0_) > opt_.budget_seconds;
  });
  res_.stats.parameter_cells = long(cells_.nodes.size() + 1) / 2;
  res_.stats.seconds_parameter_partition = seconds_since(t_cells);
  if (report)
    opt_.progress(std::to_string(res_.stats.parameter_cells) + " parameter cells (" +
                  std::to_string(res_.stats.seconds_parameter_partition) + " s)");
}

// The local check on {V <= e} (or its box H): proved within `budget` boxes, with the
// equilibrium; on success local_tree_, H_ and res_.equilibrium hold it.
bool CertifyRun::local_ok(double e, long budget) {
  const Box h = problem_.inner_box(e);
  if (!B_.contains(h)) return false;
  const Box region = Box::concat(h, P_);
  if (!level_set_ && !(problem_.lyapunov(region).upper() < c_)) return false;
  Tree t;
  if (!prove_local(
          workers_, region, cells_, opt_.batch, budget, level_set_, e, s_, split_dims_,
          [this] { return out_of_time(); }, t, res_.stats.local_boxes))
    return false;
  const CertificationProblem::Equilibrium eq = problem_.equilibrium(region);
  if (!eq.proved) return false;
  local_tree_ = std::move(t);
  H_ = h;
  res_.equilibrium = eq;
  return true;
}

// 2. The local region: eps and H (fixed eps, or the largest found).
std::optional<CertifyResult> CertifyRun::find_local_region() {
  if (opt_.progress)
    opt_.progress("local stability check (starting level " + std::to_string(c_) + ")");
  const auto t_local = Clock::now();
  partition_cells();
  if (opt_.refuse_at_parameter_cap && m_ > 0 && opt_.parameter_probes > 0 &&
      res_.stats.parameter_cells >= opt_.max_parameter_cells)
    return finish(CertifyVerdict::kRefused,
                  "the parameter partition reached its cap of " +
                      std::to_string(opt_.max_parameter_cells) +
                      " cells: the parameter box is too wide for one candidate");
  // Once the parameters are partitioned (into one cell or more), the local check splits only
  // the states: a growth try that fails then fails within its box allowance, without new
  // parameter boxes (at +-2 %, +-2 px, c = 0.001: 21.4 s with them and 2,941 parameter boxes,
  // 0.65 s without). The shell may still split the parameters where its hints say so (at
  // +-5 %, +-5 px in 40 s it reached c = 0.0058 that way, and did not certify 0.0029 without).
  split_dims_ = opt_.split_parameters_in_cells ? -1 : n_;
  level_set_ = problem_.lyapunov_is_local_quadratic();
  // A small budget for the eps search without the level set rule.
  const long search_budget = std::clamp<long>(opt_.max_local_boxes / 4, 50, 5000);
  if (opt_.eps) {
    eps_ = *opt_.eps;
    if (!(eps_ > 0.0 && (eps_ < c_ || level_set_)) || !local_ok(eps_, opt_.max_local_boxes))
      return finish(fixed_level() ? CertifyVerdict::kRefused : CertifyVerdict::kFailed,
                    local_timed_out_ ? local_budget_ended()
                                     : "the local stability check fails on the region of V <= eps");
  } else {
    // Largest eps (log-bisection) for which (b) and (c) are proved with a small budget.
    // A small inner region leaves room for the ladder; with the level set rule eps starts
    // smaller still and grows (grow_eps).
    double good = 0.0, bad = (level_set_ ? 1e-4 : 0.02) * c_;
    const long budget = level_set_ ? opt_.max_local_boxes : search_budget;
    if (local_ok(bad, budget)) {
      good = bad;
      grow_eps(good);
    } else if (auto refused = bisect_eps(bad, budget, good)) {
      return refused;
    }
    eps_ = good;
  }
  res_.eps = eps_;
  res_.local = local_tree_.partition(Box::concat(H_, P_));
  res_.stats.seconds_local = seconds_since(t_local);
  // Below this the level would leave the local region's claim: V < c on H (or, with the level
  // set rule, eps itself: {V <= eps} is then what the local check proves, and the level must
  // exceed it for the shell to make a claim beyond it; a level at or below eps is proved by the
  // local check alone).
  V_H_ = level_set_ ? 0.0 : problem_.lyapunov(Box::concat(H_, P_)).upper();
  return std::nullopt;
}

// With the level set rule the local check proves {V <= eps} by itself, with far fewer boxes
// than the shell needs: a found eps is grown (times 4, up to c) while each try is proved within
// 32 times the boxes of the one before (a try costs about 8 times the one before when it holds,
// the state boxes scaling with the radius cubed; a try that fails tends to split without end)
// and within the growth's share of the budget.
//
// The growth may use the whole budget for a fixed level (it is then the whole proof), else half
// of it (the shell's ladder gets the rest). A try is skipped when it would not end in time, and
// stopped at the end of that time. Its cost is predicted as t_last (e / e_last)^k, k measured
// on the last two tries (clamped to [1, 2]; 1.5 at first, as the volume of {V <= e} in 3
// states), so that the last try, whose factor c / e_last may be below 4, is not over-predicted
// (the target: 0.75 s, 8.7 s, then 34 s for a factor 2.4, k = 1.8 then 1.5). With a fixed level
// the try at eps = c is never skipped: it is the proof the level asks for.
void CertifyRun::grow_eps(double& good) {
  long last = long(local_tree_.nodes.size());
  const double growth_budget = fixed_level() ? budget_total_ : 0.5 * budget_total_;
  double last_cost = 0.0, last_e = good, exponent = 1.5;
  for (double e = std::min(4.0 * good, c_); level_set_ && good < c_; e = std::min(4.0 * e, c_)) {
    const double start = cost_now();
    const double predicted = last_cost * std::pow(e / last_e, exponent);
    const bool final_try = fixed_level() && e >= c_;
    if (last_cost > 0.0 && !final_try && start + predicted > growth_budget) break;
    const long allowed = std::min(opt_.max_local_boxes, std::max<long>(2000, 32 * last));
    try_deadline_ = growth_budget;
    const bool proved = local_ok(e, allowed);
    try_deadline_ = kInf;
    const double cost = cost_now() - start;
    if (opt_.progress)
      opt_.progress("local check: eps = " + std::to_string(e) +
                    (proved ? " proved" : " not proved") + " in " + std::to_string(cost) +
                    (by_work_ ? " boxes" : " s"));
    if (!proved) break;  // local_tree_ and H_ keep the last success
    if (last_cost > 0.0 && cost > 0.0)
      exponent = std::clamp(std::log(cost / last_cost) / std::log(e / last_e), 1.0, 2.0);
    last_cost = cost;
    last_e = e;
    good = e;
    last = long(local_tree_.nodes.size());
  }
}

// eps not proved at `bad`: from a tiny eps, log-bisection (6 steps) between it and `bad`, then
// the chosen eps re-proved with the full box budget. A refusal when nothing near x* is proved.
std::optional<CertifyResult> CertifyRun::bisect_eps(double bad, long budget, double& good) {
  const double lo_try = bad * 1e-10;
  if (local_timed_out_ || !local_ok(lo_try, budget))
    return finish(fixed_level() ? CertifyVerdict::kRefused : CertifyVerdict::kFailed,
                  local_timed_out_
                      ? local_budget_ended()
                      : "local exponential stability could not be proved near the equilibrium");
  good = lo_try;
  for (int it = 0; it < 6 && !local_timed_out_; ++it) {
    const double mid = std::sqrt(good * bad);
    if (local_ok(mid, budget))
      good = mid;
    else
      bad = mid;
  }
  // Re-prove at the chosen eps with the full box budget (when time is left; local_tree_, H_ and
  // the equilibrium hold the last success, which is at eps = good).
  if (!local_timed_out_ && !local_ok(good, opt_.max_local_boxes) && !local_timed_out_)
    return finish(CertifyVerdict::kFailed, "local stability check not reproducible");
  return std::nullopt;
}

// A box's enclosures, computed on a worker: V, and the shell evaluation when the level at the
// batch's start may still hold the box.
struct CertifyRun::Evaluated {
  Interval V;
  bool boundary = false, in_H = false, has_shell = false;
  CertificationProblem::Shell sh;
};

// 3. Branch and bound on B x P at level c_run, best-first in the lower bound of V: fixed (any
// failure refuses it) or lowered by cuts. Writes the rung's statistics into the run's result.
class CertifyRun::ShellSearch {
 public:
  ShellSearch(CertifyRun& run, double c_run, bool fixed)
      : r_(run),
        c_(c_run),
        fixed_(fixed),
        // With the level set rule and c <= eps, the local check proves all of {V <= c}: a box
        // of H is an inner leaf whatever its V (only V decides: no time limit).
        local_covers_(run.level_set_ && c_run <= run.eps_),
        batch_(std::max(1, run.opt_.batch)) {}

  CertifyResult run();

 private:
  using Item = std::pair<double, int>;  // (lower bound of V, node)

  void reset_statistics();
  void seed_queue();
  void evaluate_box(CertificationProblem& pb, const Box& b, double c_now, Evaluated& ev) const;
  void decide(int i, const Evaluated& ev);
  bool counterexample_at_centre(const Box& b, double vlo);
  void split(int i, const Box& b, const Interval& V, double vlo, const Eigen::VectorXd& sh_hint,
             bool boundary);
  void cut(double new_c, const std::string& why);
  void report_progress(double& last_report) const;
  CertifyResult conclude();

  double widened_lower(const Interval& V) const {
    return V.lower() - r_.s_ * (V.upper() - V.lower());
  }

  CertifyRun& r_;
  double c_;
  const bool fixed_;
  const bool local_covers_;
  const int batch_;
  Tree tree_;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue_;
  bool timed_out_ = false;
  std::string refusal_;
};

void CertifyRun::ShellSearch::reset_statistics() {
  CertifyStats& st = r_.res_.stats;
  r_.shell_work_before_ += st.shell_boxes;
  st.shell_boxes = st.leaves = st.outside = st.inner = 0;
  st.decrease = st.level_cuts = 0;
  st.max_depth = 0;
  st.threads = int(r_.workers_.size());
  st.batch = batch_;
}

// The root, and the parameter cells grafted under it (not when only a V free of the parameters
// decides).
void CertifyRun::ShellSearch::seed_queue() {
  tree_.D = r_.n_ + r_.m_;
  tree_.add(r_.root_, 0);
  if (local_covers_ && !r_.problem_.lyapunov_depends_on_parameters())
    queue_.push({0.0, 0});
  else
    for (const int leaf : graft(tree_, 0, r_.cells_, r_.n_)) queue_.push({0.0, leaf});
}

// A fixed level is refused by the first failure; a free one is lowered to new_c.
void CertifyRun::ShellSearch::cut(double new_c, const std::string& why) {
  if (fixed_) {
    if (refusal_.empty()) refusal_ = why;
    return;
  }
  if (new_c < c_) {
    c_ = new_c;
    ++r_.res_.stats.level_cuts;
  }
}

// c only decreases, so a box skipped here is outside under any later c too.
void CertifyRun::ShellSearch::evaluate_box(CertificationProblem& pb, const Box& b, double c_now,
                                           Evaluated& ev) const {
  ev.V = pb.lyapunov(b);
  const double vlo = widened_lower(ev.V);
  ev.boundary = touches_boundary(b, r_.root_, r_.n_);
  ev.in_H = r_.H_.contains(b.head(r_.n_));
  if (vlo > c_now || ev.boundary) return;
  if (ev.in_H && (local_covers_ || ev.V.upper() + r_.s_ * (ev.V.upper() - ev.V.lower()) < r_.eps_))
    return;
  ev.sh = pb.shell(b);
  ev.has_shell = true;
}

void CertifyRun::ShellSearch::report_progress(double& last_report) const {
  if (!r_.opt_.progress || seconds_since(r_.t0_) - last_report <= 5.0) return;
  last_report = seconds_since(r_.t0_);
  r_.opt_.progress("c = " + std::to_string(c_) + ": " + std::to_string(r_.res_.stats.shell_boxes) +
                   " shell boxes, " + std::to_string(queue_.size()) + " pending, " +
                   std::to_string(int(last_report)) + " s" +
                   (r_.by_work_ ? ", " + std::to_string(r_.work_used()) + " of " +
                                      std::to_string(r_.opt_.work_budget) + " boxes"
                                : " of " + std::to_string(int(r_.opt_.budget_seconds)) + " s"));
}

// A counterexample at the centre of b (V in [eps, c], invalid or not decreasing), improved by a
// local search when the level is free, lowers (or refuses) the level. True when b is then
// outside.
bool CertifyRun::ShellSearch::counterexample_at_centre(const Box& b, double vlo) {
  CertificationProblem& problem = r_.problem_;
  const CertificationProblem::Point pt = problem.point(b.mid());
  if (!(pt.V <= c_ && pt.V >= r_.eps_ && (!pt.defined || pt.margin <= 0.0 || pt.Vdot >= 0.0)))
    return false;
  double v_cex = pt.V;
  Counterexample cx;
  cx.kind = (!pt.defined || pt.margin <= 0.0) ? CounterexampleKind::kValidity
                                              : CounterexampleKind::kDecrease;
  cx.z = b.mid(), cx.V = pt.V, cx.Vdot = pt.Vdot, cx.margin = pt.margin;
  if (!fixed_) {
    Falsifier fz(problem, r_.opt_, Box::concat(problem.search_box(), r_.P_));
    fz.floor = r_.eps_;
    if (auto better = fz.local_search(b.mid(), cx.kind == CounterexampleKind::kDecrease, 200))
      if (better->V < v_cex) cx = *better, v_cex = better->V;
    r_.res_.stats.search_points += fz.points_evaluated;
  }
  r_.res_.counterexamples.push_back(cx);
  cut(v_cex * (1.0 - r_.opt_.level_margin),
      "a counterexample (" + std::string(to_string(cx.kind)) +
          ") lies inside the level set, at V = " + std::to_string(v_cex));
  return vlo > c_;
}

// Splits an undecided box where its hint (or, on the boundary, where V varies) says; at the
// smallest size the level goes below it instead.
void CertifyRun::ShellSearch::split(int i, const Box& b, const Interval& V, double vlo,
                                    const Eigen::VectorXd& sh_hint, bool boundary) {
  Eigen::VectorXd hint = sh_hint;
  if (boundary) {
    // Only V decides here: split where V varies.
    hint = Eigen::VectorXd::Zero(b.dim());
    const int upto = r_.problem_.lyapunov_depends_on_parameters() ? b.dim() : r_.n_;
    for (int k = 0; k < upto; ++k)
      hint(k) = (b.hi(k) - b.lo(k)) / std::max(1e-300, r_.root_.hi(k) - r_.root_.lo(k));
  }
  const int d = choose_split(b, r_.root_, hint, r_.opt_.min_relative_width);
  if (d < 0) {
    // Smallest size and not proved: the level goes below this box.
    cut(vlo * (1.0 - 1e-9),
        "a box at the smallest size could not be proved, at V >= " + std::to_string(V.lower()));
    tree_.nodes[i].verdict = BoxVerdict::kOutside;
    return;
  }
  const auto children = tree_.split(i, b, d, split_point(b.lo(d), b.hi(d)));
  r_.res_.stats.max_depth = std::max(r_.res_.stats.max_depth, tree_.nodes[children.first].depth);
  const double lb = std::max(0.0, vlo);
  queue_.push({lb, children.first});
  queue_.push({lb, children.second});
}

// The verdict of node i from its enclosures: outside, inner, decrease, or split.
void CertifyRun::ShellSearch::decide(int i, const Evaluated& ev) {
  const Box b = tree_.box(i);
  const Interval V = ev.V;
  const double vlo = widened_lower(V);
  if (vlo > c_) {
    tree_.nodes[i].verdict = BoxVerdict::kOutside;
    return;
  }
  if (!ev.boundary && ev.in_H &&
      (local_covers_ || V.upper() + r_.s_ * (V.upper() - V.lower()) < r_.eps_)) {
    tree_.nodes[i].verdict = BoxVerdict::kInner;
    return;
  }
  CertificationProblem::Shell sh;
  if (!ev.boundary) {
    sh = ev.has_shell ? ev.sh : r_.problem_.shell(b);
    ++r_.res_.stats.shell_boxes;
    const double w = sh.Vdot.upper() - sh.Vdot.lower();
    const double svlo = widened_lower(sh.V);
    if (sh.defined && sh.valid && sh.Vdot.upper() + r_.s_ * w < 0.0 &&
        (ev.in_H || svlo > r_.eps_)) {
      tree_.nodes[i].verdict = BoxVerdict::kDecrease;
      return;
    }
    if (counterexample_at_centre(b, vlo)) {
      tree_.nodes[i].verdict = BoxVerdict::kOutside;
      return;
    }
  }
  split(i, b, V, vlo, sh.hint, ev.boundary);
}

// The verdict of the rung: refused, failed (the level fell to the local region) or certified,
// with the leaves counted.
CertifyResult CertifyRun::ShellSearch::conclude() {
  CertifyResult& res = r_.res_;
  res.stats.timed_out = timed_out_;
  if (!refusal_.empty()) {
    res.level = c_;
    return r_.finish(CertifyVerdict::kRefused, refusal_);
  }
  if (timed_out_) {
    if (fixed_) {
      res.level = c_;
      return r_.finish(CertifyVerdict::kRefused,
                       "the " + r_.budget_name_ + " ended before the level was proved");
    }
    // Pending boxes become outside leaves under the smallest of their V bounds.
    while (!queue_.empty()) {
      const int i = queue_.top().second;
      queue_.pop();
      c_ = std::min(c_, widened_lower(r_.problem_.lyapunov(tree_.box(i))) * (1.0 - 1e-9));
      tree_.nodes[i].verdict = BoxVerdict::kOutside;
    }
  }
  // The level must stay above the local region and eps: leaves certified earlier stay valid for
  // a lower c, but the inner region must lie below it.
  res.level = c_;
  res.shell = tree_.partition(r_.root_);
  if (!r_.level_set_ && (!(c_ > r_.eps_) || !(r_.V_H_ < c_)))
    return r_.finish(fixed_ ? CertifyVerdict::kRefused : CertifyVerdict::kFailed,
                     "the level fell to the local region (c = " + std::to_string(c_) +
                         ", eps = " + std::to_string(r_.eps_) + ")");
  // (Boxes were only marked outside against the current c, which only decreased, so every
  // outside leaf's V bound exceeds the final c by construction.)
  for (const Tree::Node& nd : tree_.nodes) {
    if (nd.lower >= 0) continue;
    if (nd.verdict == BoxVerdict::kOutside) ++res.stats.outside;
    if (nd.verdict == BoxVerdict::kInner) ++res.stats.inner;
    if (nd.verdict == BoxVerdict::kDecrease) ++res.stats.decrease;
    ++res.stats.leaves;
  }
  res.stats.local = res.local.count(BoxVerdict::kLocal);
  return r_.finish(
      CertifyVerdict::kCertified,
      timed_out_ ? r_.budget_name_ + " reached: level lowered to the pending boxes" : "");
}

CertifyResult CertifyRun::ShellSearch::run() {
  reset_statistics();
  const auto t_bb = Clock::now();
  seed_queue();
  if (r_.opt_.progress)
    r_.opt_.progress("branch and bound at c = " + std::to_string(c_) + (fixed_ ? " (fixed)" : ""));
  double last_report = seconds_since(r_.t0_);
  std::vector<int> ids;
  std::vector<Evaluated> evaluated;
  while (!queue_.empty() && refusal_.empty()) {
    if ((r_.cost_now() > r_.budget_total_ && !local_covers_) ||
        long(tree_.nodes.size()) + 2 * batch_ > r_.opt_.max_boxes) {
      timed_out_ = true;
      break;
    }
    report_progress(last_report);
    ids.clear();
    while (!queue_.empty() && int(ids.size()) < batch_) {
      ids.push_back(queue_.top().second);
      queue_.pop();
    }
    // Enclosures of the batch in parallel on the workers, decided in order.
    evaluated.assign(ids.size(), Evaluated{});
    const double c_batch = c_;
    for_each_on_workers(r_.workers_, int(ids.size()), [&](CertificationProblem& pb, int k) {
      evaluate_box(pb, tree_.box(ids[k]), c_batch, evaluated[k]);
    });
    for (int k = 0; k < int(ids.size()); ++k) {
      if (refusal_.empty())
        decide(ids[k], evaluated[k]);
      else
        queue_.push({0.0, ids[k]});  // undecided (the run is refused anyway)
    }
  }
  r_.res_.stats.seconds_branch_and_bound = seconds_since(t_bb);
  return conclude();
}

CertifyResult CertifyRun::branch_and_bound(double c_run, bool fixed) {
  return ShellSearch(*this, c_run, fixed).run();
}

// A ladder of fixed levels (fractions of the starting level, ascending) while they are
// certified, then the starting level itself with cuts; the largest certified level wins.
CertifyResult CertifyRun::ladder() {
  CertifyResult best;
  bool have = false;
  std::string stop;
  if (level_set_) {  // {V <= eps}, proved by the local check alone
    best = branch_and_bound(eps_, true);
    have = best.verdict == CertifyVerdict::kCertified;
  }
  for (const double f : kLadder) {
    const double ck = f * c_;
    if (!(ck > eps_) || !(V_H_ < ck)) continue;
    if (cost_now() > budget_total_) break;
    CertifyResult r = branch_and_bound(ck, true);
    if (r.verdict != CertifyVerdict::kCertified) {
      stop = "the level " + std::to_string(ck) + " was refused: " + r.detail;
      break;
    }
    best = std::move(r);
    have = true;
  }
  if (stop.empty() && cost_now() < budget_total_) {
    CertifyResult r = branch_and_bound(c_, false);
    if (r.verdict == CertifyVerdict::kCertified && (!have || r.level > best.level)) {
      best = std::move(r);
      have = true;
    } else if (r.verdict != CertifyVerdict::kCertified) {
      stop = "the starting level " + std::to_string(c_) + " failed: " + r.detail;
    }
  }
  if (!have) {
    res_.level = 0.0;
    return finish(CertifyVerdict::kFailed, "no level of the ladder was certified (" + stop + ")");
  }
  best.detail = "the largest certified level of a ladder" + (stop.empty() ? "" : "; " + stop);
  best.counterexamples = res_.counterexamples;
  best.stats.seconds_total = seconds_since(t0_);
  best.stats.work = work_used();
  return best;
}

CertifyResult CertifyRun::run() {
  make_workers();
  if (const std::string f = rounding_failure(); !f.empty()) {
    res_.verdict = CertifyVerdict::kFailed;
    res_.detail = "rounding: " + f + "; nothing was certified";
    return res_;
  }
  res_.stats.work_budget = opt_.work_budget;
  falsify();
  if (auto refused = choose_level()) return *refused;
  if (auto refused = find_local_region()) return *refused;
  // 3. The shell: branch and bound on B x P at one level, or the ladder.
  if (fixed_level() || !opt_.ladder) return branch_and_bound(c_, fixed_level());
  return ladder();
}

}  // namespace

CertifyResult certify(CertificationProblem& problem, const CertifyOptions& opt) {
  check_certify_options(opt);
  return CertifyRun(problem, opt).run();
}

}  // namespace slvs::inline verify
