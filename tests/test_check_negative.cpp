// The negative suite of the independent checker (check_certificate, check_certificate.hpp): forged,
// relabelled and edited certificates must all be rejected, and the suite shows it can fail:
// with the checker's dV/dt test switched off, or its positive-definiteness test, a forged
// certificate is accepted. Every certificate here is made with a work budget (deterministic).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <string>
#include <thread>
#include <vector>

#include <slvs/checker/check_certificate.hpp>
#include <slvs/scenario/scenario_toml.hpp>
#include <slvs/verify/certify_polynomial.hpp>
#include <slvs/verify/certify_servo.hpp>
#include <slvs/verify/interval.hpp>

#include "checker_verdict.hpp"
#include "scenario_builders.hpp"

namespace slvs {
namespace {

using json = nlohmann::json;

// Why the last certificate given to accepted() was rejected (for the messages of the tests that
// expect it accepted).
std::string last_failure;

bool accepted(const json& cert, CheckOptions o = {}) {
  const bool ok = testing::checker_accepts(cert, last_failure, o);
  if (std::getenv("SLVS_TEST_VERBOSE")) std::printf("rejected: %s\n", last_failure.c_str());
  return ok;
}
bool accepted_text(const std::string& text) {
  CheckOptions o;
  o.stop_at_first_failure = true;
  try {
    return check_certificate(text, o).ok;
  } catch (const std::runtime_error&) {
    return false;
  }
}

json vec(const Eigen::VectorXd& v) {
  json a = json::array();
  for (int i = 0; i < v.size(); ++i) a.push_back(v(i));
  return a;
}

Eigen::VectorXd vector_from(const json& j) {
  Eigen::VectorXd v(j.size());
  for (std::size_t i = 0; i < j.size(); ++i) v(i) = j[i].get<double>();
  return v;
}

using Labeller = std::function<std::string(const Eigen::VectorXd&, const Eigen::VectorXd&)>;

// A tree over [lo, hi], written as certificates write trees: a box gets label(lo, hi), and is
// bisected (the first `split_dims` dimensions in turn) while the label is "" and the depth below
// `max_depth` (then it is "decrease").
json forged_tree(const Eigen::VectorXd& lo, const Eigen::VectorXd& hi, int split_dims,
                 int max_depth, const Labeller& label) {
  json nodes = json::array(), boxes = json::array();
  const std::function<void(const Eigen::VectorXd&, const Eigen::VectorXd&, int)> build =
      [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b, int level) {
        std::string v = label(a, b);
        if (v.empty() && level == max_depth) v = "decrease";
        if (!v.empty()) {
          nodes.push_back(v);
          boxes.push_back(json::array({v, vec(a), vec(b)}));
          return;
        }
        const int d = level % split_dims;
        const double mid = 0.5 * (a(d) + b(d));
        nodes.push_back(json::array({d, mid}));
        Eigen::VectorXd b1 = b, a2 = a;
        b1(d) = mid, a2(d) = mid;
        build(a, b1, level + 1);
        build(a2, b, level + 1);
      };
  build(lo, hi, 0);
  return {{"root", {{"lower", vec(lo)}, {"upper", vec(hi)}}}, {"tree", nodes}, {"boxes", boxes}};
}

// Smallest and largest (x - c)' P (x - c) over the states of a box, bounded through the
// eigenvalues of P and the distances from c to the box (exact for P = I).
double min_V(const Eigen::MatrixXd& P, const Eigen::VectorXd& c, const Eigen::VectorXd& lo,
             const Eigen::VectorXd& hi) {
  const int n = int(c.size());
  double d2 = 0.0;
  for (int i = 0; i < n; ++i) {
    const double d = std::max({lo(i) - c(i), c(i) - hi(i), 0.0});
    d2 += d * d;
  }
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(P).eigenvalues().minCoeff() * d2;
}
double max_V(const Eigen::MatrixXd& P, const Eigen::VectorXd& c, const Eigen::VectorXd& lo,
             const Eigen::VectorXd& hi) {
  const int n = int(c.size());
  double d2 = 0.0;
  for (int i = 0; i < n; ++i) {
    const double d = std::max(std::abs(lo(i) - c(i)), std::abs(hi(i) - c(i)));
    d2 += d * d;
  }
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(P).eigenvalues().maxCoeff() * d2;
}

// Changes the first `count` leaves with verdict `from` to `to` (count < 0: all), in the tree and
// in its boxes alike.
int relabel(json& tree, const std::string& from, const std::string& to, int count = -1) {
  int changed = 0;
  std::size_t leaf = 0;
  for (auto& node : tree["tree"]) {
    if (!node.is_string()) continue;
    if (node == from && (count < 0 || changed < count)) {
      node = to;
      tree["boxes"][leaf][0] = to;
      ++changed;
    }
    ++leaf;
  }
  return changed;
}

// The shell labels a certifier would give from V alone (the claims' conditions on V and H):
// outside where V > c, inner inside H below eps (any V when eps >= c), decrease where V > eps or
// inside H; "" (split) elsewhere, and outside the root's interior the boundary rule.
Labeller shell_labels(const Eigen::MatrixXd& P, const Eigen::VectorXd& x, double c, double eps,
                      const Eigen::VectorXd& H_lo, const Eigen::VectorXd& H_hi,
                      const Eigen::VectorXd& root_lo, const Eigen::VectorXd& root_hi) {
  return [=](const Eigen::VectorXd& a, const Eigen::VectorXd& b) -> std::string {
    const int n = int(x.size());
    const Eigen::VectorXd as = a.head(n), bs = b.head(n);
    if (min_V(P, x, as, bs) > c) return "outside";
    if ((as.array() <= root_lo.head(n).array()).any() ||
        (bs.array() >= root_hi.head(n).array()).any())
      return "";  // the boundary rule: only outside leaves touch the root's boundary
    const bool in_H = (as.array() >= H_lo.array()).all() && (bs.array() <= H_hi.array()).all();
    if (in_H && (eps >= c || max_V(P, x, as, bs) < eps)) return "inner";
    if (in_H || min_V(P, x, as, bs) > eps) return "decrease";
    return "";
  };
}
Labeller local_labels(const Eigen::MatrixXd& P, const Eigen::VectorXd& x, double eps) {
  return [=](const Eigen::VectorXd& a, const Eigen::VectorXd& b) -> std::string {
    const int n = int(x.size());
    return min_V(P, x, a.head(n), b.head(n)) > eps ? "outside" : "local";
  };
}

// ---- polynomial fields ------------------------------------------------------------------------

json cubic_certificate(double level) {
  CertifyOptions o;
  o.level = level;
  o.work_budget = 100'000;
  const PolynomialCertificate cert = certify_polynomial(
      cubic_field(), Box(Eigen::VectorXd::Constant(1, -3.0), Eigen::VectorXd::Constant(1, 3.0)),
      Eigen::MatrixXd::Identity(1, 1), Eigen::VectorXd::Zero(1), o);
  EXPECT_EQ(cert.result.verdict, CertifyVerdict::kCertified) << cert.result.detail;
  return json::parse(polynomial_certificate_json(cert));
}

// A forged cubic certificate for level c with inner level eps: the shell over the certifier's
// root rule (1.5 sqrt(c)) labelled by V alone (outside where V > c, inner inside H below eps,
// decrease elsewhere), the local tree over H = [-h, h] (outside where V > eps, else local).
json forged_cubic(double c, double eps, double h) {
  json cert = cubic_certificate(0.5);
  const Eigen::MatrixXd P = Eigen::MatrixXd::Identity(1, 1);
  const Eigen::VectorXd z = Eigen::VectorXd::Zero(1), H_lo = Eigen::VectorXd::Constant(1, -h),
                        H_hi = Eigen::VectorXd::Constant(1, h);
  const double r = 1.5 * std::sqrt(c);
  cert["level"] = c;
  cert["eps"] = eps;
  const Eigen::VectorXd lo = Eigen::VectorXd::Constant(1, -r), hi = Eigen::VectorXd::Constant(1, r);
  cert["shell"] = forged_tree(lo, hi, 1, 16, shell_labels(P, z, c, eps, H_lo, H_hi, lo, hi));
  cert["local"] = forged_tree(H_lo, H_hi, 1, 5, local_labels(P, z, eps));
  return cert;
}

TEST(CheckerKnownAnswers, CubicCertifiedAndChecked) {
  const json cert = cubic_certificate(0.9);
  EXPECT_EQ(cert["system"]["kind"], "polynomial");
  CheckOptions o;
  const CheckResult r = check_certificate(cert.dump(), o);
  EXPECT_TRUE(r.ok) << (r.failures.empty() ? "" : r.failures[0]);
  EXPECT_EQ(r.system, "polynomial");
  EXPECT_GT(r.samples, 0);
}

// No certificate of the cubic at c >= 1 passes: dV/dt = 0 at x = +-1. A forged one (the
// certifier's own kind of tree, labelled by V) is rejected at c = 1 and 1.5 ...
TEST(CheckerKnownAnswers, CubicRejectedAtOneAndAbove) {
  for (const double c : {1.0, 1.5}) {
    const json forged = forged_cubic(c, 0.1, 0.5);
    EXPECT_FALSE(accepted(forged)) << "c = " << c;
    // ... and accepted once the checker's dV/dt test is switched off: the suite can fail.
    CheckOptions off;
    off.skip_decrease_test = true;
    EXPECT_TRUE(accepted(forged, off)) << "c = " << c << ": " << last_failure;
  }
}

// With eps >= c the local tree alone proves {V <= c} (the level set rule): a forged local tree
// over H = [-1.4, 1.4] at c = eps = 1.5 is rejected (df/dx = -1 + 3 x^2 > 0 beyond 0.58), and
// accepted with the positive-definiteness test switched off.
TEST(CheckerKnownAnswers, CubicLocalTreeNeedsTheDefinitenessTest) {
  const json forged = forged_cubic(1.5, 1.5, 1.4);
  EXPECT_FALSE(accepted(forged));
  CheckOptions off;
  off.skip_definiteness_test = true;
  EXPECT_TRUE(accepted(forged, off)) << last_failure;
}

json parrilo_certificate(std::optional<double> level) {
  CertifyOptions o;
  o.level = level;
  o.work_budget = 400'000;
  o.level_margin = 1e-3;
  const PolynomialCertificate cert =
      certify_polynomial(parrilo_field(), Box(Eigen::Vector2d(-5, -5), Eigen::Vector2d(5, 5)),
                         Eigen::MatrixXd::Identity(2, 2), Eigen::VectorXd::Zero(2), o);
  EXPECT_EQ(cert.result.verdict, CertifyVerdict::kCertified) << cert.result.detail;
  return json::parse(polynomial_certificate_json(cert));
}

// Parrilo's example 7.2: certified within 2 % below c = 2.66673^2 = 7.1114 and checked; a
// forged certificate at 7.2 (above the true level) is rejected.
TEST(CheckerKnownAnswers, ParriloCertifiedCheckedAndRejectedAt7_2) {
  const json cert = parrilo_certificate(std::nullopt);
  const double c_true = 2.66673 * 2.66673;
  EXPECT_GE(cert["level"].get<double>(), 0.98 * c_true);
  EXPECT_LE(cert["level"].get<double>(), c_true * (1 + 1e-5));
  const CheckResult r = check_certificate(cert.dump(), CheckOptions{});
  EXPECT_TRUE(r.ok) << (r.failures.empty() ? "" : r.failures[0]);

  json forged = cert;
  const double c = 7.2, r2 = 1.5 * std::sqrt(c);
  const double eps = cert["eps"].get<double>();
  const Eigen::MatrixXd P = Eigen::MatrixXd::Identity(2, 2);
  const Eigen::VectorXd z = Eigen::VectorXd::Zero(2);
  const Eigen::VectorXd H_lo = vector_from(cert["local"]["root"]["lower"]),
                        H_hi = vector_from(cert["local"]["root"]["upper"]);
  forged["level"] = c;
  const Eigen::Vector2d lo(-r2, -r2), hi(r2, r2);
  forged["shell"] = forged_tree(lo, hi, 2, 16, shell_labels(P, z, c, eps, H_lo, H_hi, lo, hi));
  EXPECT_FALSE(accepted(forged));
  CheckOptions off;
  off.skip_decrease_test = true;
  EXPECT_TRUE(accepted(forged, off)) << last_failure;
}

// ---- the servo loop ---------------------------------------------------------------------------

// fx_scale in [0.999, 1.001] at c = 0.0005: with eps = c / 5 fixed the shell proves the ring
// eps <= V <= c (decrease leaves) and the local tree {V <= eps}; with eps free the level set rule
// grows it to c and the local tree proves everything.
json servo_certificate(bool with_shell) {
  ServoCertifyOptions o;
  o.certify.level = 0.0005;
  if (with_shell) o.certify.eps = 0.0001;
  o.certify.work_budget = 2'000'000;
  const ServoCertificate cert = certify_servo(testing::decoupled_taught_scenario(),
                                              {{ServoParameter::kFxScale, 0.999, 1.001}}, o);
  EXPECT_EQ(cert.result.verdict, CertifyVerdict::kCertified) << cert.result.detail;
  return json::parse(certificate_json(cert));
}

class CheckerServo : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    shell_ = new json(servo_certificate(true));
    local_ = new json(servo_certificate(false));
  }
  static void TearDownTestSuite() {
    delete shell_;
    delete local_;
  }
  // The certificate with its scenario edited.
  static json edited(const json& cert, const std::function<void(Scenario&)>& edit) {
    Scenario s = parse_scenario(cert["scenario_toml"].get<std::string>());
    edit(s);
    json out = cert;
    out["scenario_toml"] = scenario_to_toml(s);
    return out;
  }
  static json* shell_;
  static json* local_;
};
json* CheckerServo::shell_ = nullptr;
json* CheckerServo::local_ = nullptr;

TEST_F(CheckerServo, GenuineCertificatesPass) {
  for (const json* cert : {shell_, local_}) {
    const CheckResult r = check_certificate(cert->dump(), CheckOptions{});
    EXPECT_TRUE(r.ok) << (r.failures.empty() ? "" : r.failures[0]);
    EXPECT_EQ(r.system, "servo_planar");
    EXPECT_GT(r.samples, 0);  // the full-pose simulator inside every enclosure
  }
  int decrease = 0, local = 0;
  for (const auto& b : (*shell_)["shell"]["boxes"]) decrease += b[0] == "decrease";
  for (const auto& b : (*local_)["local"]["boxes"]) local += b[0] == "local";
  EXPECT_GT(decrease, 0);
  EXPECT_GT(local, 0);
}

// Verdicts belong to one tree each: the shell's are outside, inner and decrease; the local
// tree's local and outside. Relabelling every decrease leaf as local passed the old checker.
TEST_F(CheckerServo, RelabelledLeavesAreRejected) {
  struct Case {
    const json* cert;
    const char *tree, *from, *to;
    int count;
  };
  const Case cases[] = {
      {shell_, "shell", "decrease", "local", -1},  {shell_, "shell", "decrease", "inner", -1},
      {shell_, "shell", "outside", "decrease", 1}, {shell_, "shell", "decrease", "Decrease", 1},
      {shell_, "shell", "decrease", "outside", 1}, {local_, "local", "local", "decrease", 1},
      {local_, "local", "local", "inner", 1},      {shell_, "local", "local", "outside", -1},
      {local_, "shell", "inner", "local", -1},
  };
  for (const Case& k : cases) {
    json forged = *k.cert;
    ASSERT_GT(relabel(forged[k.tree], k.from, k.to, k.count), 0) << k.tree << " " << k.from;
    EXPECT_FALSE(accepted(forged)) << k.tree << ": " << k.from << " -> " << k.to;
  }
}

// A fresh tree over the level box of 3 times the falsification bound (where a spot provably
// leaves the image), labelled as the certifier would from V alone, decrease or local.
TEST_F(CheckerServo, FreshTreeAboveTheFalsificationBoundIsRejected) {
  const json& cert = *shell_;
  const double bound = cert["falsification_bound"].get<double>();
  ASSERT_GT(bound, cert["level"].get<double>());
  const double c = 3 * bound, eps = cert["eps"].get<double>();
  Eigen::Matrix3d P;
  for (int i = 0; i < 3; ++i) P.row(i) = vector_from(cert["candidate"]["P"][i]).transpose();
  const Eigen::VectorXd x = vector_from(cert["candidate"]["center"]);
  const Eigen::Matrix3d Pi = P.inverse();
  Eigen::VectorXd lo(4), hi(4);
  for (int i = 0; i < 3; ++i) {
    const double h = 1.5 * std::sqrt(c * Pi(i, i));
    lo(i) = x(i) - h, hi(i) = x(i) + h;
  }
  lo(3) = 0.999, hi(3) = 1.001;
  const Eigen::VectorXd H_lo = vector_from(cert["local"]["root"]["lower"]).head(3),
                        H_hi = vector_from(cert["local"]["root"]["upper"]).head(3);
  for (const std::string inside : {"decrease", "local"}) {
    json forged = cert;
    forged["level"] = c;
    const Labeller base = shell_labels(P, x, c, eps, H_lo, H_hi, lo, hi);
    forged["shell"] =
        forged_tree(lo, hi, 3, 15, [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
          const std::string v = base(a, b);
          return v == "decrease" ? inside : v;
        });
    EXPECT_FALSE(accepted(forged)) << inside;
  }
}

// Edits of the scenario: systems the proof does not cover are refused by the checker itself;
// the others change the loop so that the claims fail.
TEST_F(CheckerServo, ScenarioEditsAreRejected) {
  const std::pair<const char*, std::function<void(Scenario&)>> edits[] = {
      {"gain < 0", [](Scenario& s) { s.controller.gain = -1.0; }},
      {"gain = 0", [](Scenario& s) { s.controller.gain = 0.0; }},
      {"hand-eye 120 deg",
       [](Scenario& s) {
         s.errors.hand_eye_rotation_deg = {0, 0, 120};
       }},
      {"distortion", [](Scenario& s) { s.camera.k1 = 0.3; }},
      {"discrete", [](Scenario& s) { s.simulation.mode = SimulationMode::kDiscrete; }},
      {"saturation", [](Scenario& s) { s.controller.max_linear_speed = 0.1; }},
      {"angular saturation", [](Scenario& s) { s.controller.max_angular_speed = 0.1; }},
      {"adaptive gain", [](Scenario& s) { s.controller.gain_at_zero = 3.0; }},
      {"sphere",
       [](Scenario& s) {
         s.surface.type = SurfaceType::kSphere;
         s.surface.center = Eigen::Vector3d(0, 0, -1.0);
         s.surface.radius = 1.0;
       }},
      {"model s*", [](Scenario& s) { s.task.desired = DesiredSource::kModel; }},
      {"desired depth", [](Scenario& s) { s.task.desired_depth = 0.65; }},
  };
  for (const auto& [name, edit] : edits) {
    json forged;
    try {
      forged = edited(*shell_, edit);
    } catch (const std::exception&) {
      continue;  // the scenario itself refuses the edit (parse or write): nothing to check
    }
    EXPECT_FALSE(accepted(forged)) << name;
  }
  // The checker names what it refuses.
  const CheckResult r = check_certificate(
      edited(*shell_, [](Scenario& s) { s.camera.k1 = 0.3; }).dump(), CheckOptions{});
  ASSERT_FALSE(r.ok);
  EXPECT_NE(r.failures[0].find("camera.k1"), std::string::npos) << r.failures[0];
}

// The parameter box widened consistently (parameters, both roots and the leaves at its faces)
// to fx_scale in [0.5, 3]: at 3 the spots leave the image at the desired pose.
TEST_F(CheckerServo, WidenedParameterBoxIsRejected) {
  json forged = *shell_;
  const double lo = 0.999, hi = 1.001, new_lo = 0.5, new_hi = 3.0;
  forged["parameters"][0]["lower"] = new_lo;
  forged["parameters"][0]["upper"] = new_hi;
  for (const char* t : {"shell", "local"}) {
    json& tree = forged[t];
    auto widen = [&](json& lower, json& upper) {
      if (lower[3].get<double>() == lo) lower[3] = new_lo;
      if (upper[3].get<double>() == hi) upper[3] = new_hi;
    };
    widen(tree["root"]["lower"], tree["root"]["upper"]);
    for (auto& b : tree["boxes"]) widen(b[1], b[2]);
  }
  EXPECT_FALSE(accepted(forged));
  // A repeated parameter is refused.
  json repeated = *shell_;
  repeated["parameters"].push_back(repeated["parameters"][0]);
  EXPECT_FALSE(accepted(repeated));
}

TEST_F(CheckerServo, AnotherPMovedCentreOrDeletedLeafIsRejected) {
  json p = *shell_;
  p["candidate"]["P"][0][0] = 0.01 * p["candidate"]["P"][0][0].get<double>();
  EXPECT_FALSE(accepted(p)) << "P";
  json indefinite = *shell_;
  indefinite["candidate"]["P"][1][1] = -1.0;
  EXPECT_FALSE(accepted(indefinite)) << "indefinite P";
  json centre = *shell_;
  centre["candidate"]["center"][2] = centre["candidate"]["center"][2].get<double>() + 1e-3;
  EXPECT_FALSE(accepted(centre)) << "centre";
  json leaf = *shell_;
  leaf["shell"]["tree"].erase(leaf["shell"]["tree"].size() - 1);
  leaf["shell"]["boxes"].erase(leaf["shell"]["boxes"].size() - 1);
  EXPECT_FALSE(accepted(leaf)) << "a leaf deleted";
  json box = *shell_;
  box["shell"]["boxes"].erase(0);
  EXPECT_FALSE(accepted(box)) << "a listed box deleted";
  json level = *shell_;
  level["eps"] = 0.0;
  EXPECT_FALSE(accepted(level)) << "eps = 0";
}

// NaN and infinities, written as JSON can carry them (NaN is not JSON; 1e999 overflows to inf;
// a NaN set in the document is written as null), in every kind of number the certificate holds.
TEST_F(CheckerServo, NonFiniteNumbersAreRejected) {
  const double mark = 123456.78125;  // exact in binary and in text
  const std::function<void(json&)> places[] = {
      [&](json& j) { j["level"] = mark; },
      [&](json& j) { j["eps"] = mark; },
      [&](json& j) { j["candidate"]["P"][0][0] = mark; },
      [&](json& j) { j["candidate"]["center"][1] = mark; },
      [&](json& j) { j["shell"]["root"]["lower"][0] = mark; },
      [&](json& j) { j["local"]["root"]["upper"][2] = mark; },
      [&](json& j) { j["parameters"][0]["lower"] = mark; },
      [&](json& j) { j["shell"]["boxes"][0][1][1] = mark; },
      [&](json& j) {
        for (auto& n : j["shell"]["tree"])
          if (n.is_array()) {
            n[1] = mark;
            break;
          }
      },
      [&](json& j) { j["falsification_bound"] = mark; },  // not used by the proof: still refused
  };
  for (std::size_t k = 0; k < std::size(places); ++k) {
    json j = *local_;
    places[k](j);
    const std::string text = j.dump();
    const std::size_t at = text.find("123456.78125");
    ASSERT_NE(at, std::string::npos) << k;
    for (const std::string bad : {"NaN", "1e999", "-1e999", "Infinity", "null"}) {
      if (bad == "null" && k + 1 == std::size(places)) continue;  // no bound found: null is valid
      std::string t = text;
      t.replace(at, 12, bad);
      EXPECT_FALSE(accepted_text(t)) << "place " << k << ": " << bad;
    }
  }
}

// The servo suite can fail too: the loop with the hand-eye rotation at 120 deg (unstable: the
// angular screw turned beyond 90 deg) is rejected, and accepted once the positive-definiteness
// test is switched off (the local tree proves the whole set; validity and the equilibrium hold).
TEST_F(CheckerServo, UnstableLoopIsAcceptedOnlyWithoutTheDefinitenessTest) {
  const json forged = edited(*local_, [](Scenario& s) {
    s.errors.hand_eye_rotation_deg = {0, 0, 120};
  });
  EXPECT_FALSE(accepted(forged));
  CheckOptions off;
  off.skip_definiteness_test = true;
  EXPECT_TRUE(accepted(forged, off)) << last_failure;
}

// Directed rounding is honoured on every thread a proof may run on (the certifier runs the same
// self-test on each of its workers first and refuses to certify otherwise).
TEST(Rounding, SelfTestPassesOnEveryThread) {
  std::vector<std::string> results(3, "not run");
  std::vector<std::thread> threads;
  for (int t = 0; t < 3; ++t)
    threads.emplace_back([&results, t] { results[t] = directed_rounding_self_test(); });
  for (auto& t : threads) t.join();
  for (const std::string& r : results) EXPECT_EQ(r, "");
  EXPECT_EQ(directed_rounding_self_test(), "");
}

}  // namespace
}  // namespace slvs
