// Certified regions of attraction of the planar servo loop (docs/certify.md).
//
// The claim a certificate makes: for every parameter p in the box (true intrinsics errors,
// gain), every start x = (alpha, beta, gamma) (the true plane in the camera frame) of the root
// box B with V(x; p) <= c converges to the equilibrium x*(p) under the reduced planar closed loop
// (interval_servo.hpp), every spot staying valid on the way. With s* taught x*(p) = x_d, the
// desired plane, for every p; with s* from the model x*(p) is proved to exist in a small box (a
// fixed p, or a narrow box, is what makes sense then).
//
// Candidates:
//   quadratic  V = (x - x*)' P (x - x*), P from the Lyapunov equation A' P + P A = -I of the
//              linearisation A at (x*, p_centre) (optionally improved by NLopt: lyapunov.hpp);
//   error      V = |e(x; p)|^2 = |s - s*|^2 (the feature error), with the same P for the local
//              check near x*.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include <slvs/model/enum_names.hpp>
#include <slvs/parallel/param_range.hpp>
#include <slvs/verify/certify.hpp>
#include <slvs/verify/interval_servo.hpp>

namespace slvs::inline verify {

enum class CandidateKind { kQuadratic, kError };
constexpr auto names_of(CandidateKind) {
  return names_in_order<CandidateKind>({"quadratic", "error"});
}

struct ServoCandidate {
  CandidateKind kind = CandidateKind::kQuadratic;
  Eigen::Matrix3d P = Eigen::Matrix3d::Identity();   // quadratic V; the local check's P (both)
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  // x* (centre of the parameter box)
};

struct ServoParameterRange {
  ServoParameter parameter;
  double lower = 0.0, upper = 0.0;
};

// The parameter box of `slvs certify --param KEY=LO:HI ...`: at least one range, each KEY a
// servo parameter (servo_parameter_from_key), no :N. Throws AnalysisError naming the text.
std::vector<ServoParameterRange> parse_servo_parameter_ranges(
    const std::vector<std::string>& texts);

class ServoCertificationProblem : public CertificationProblem {
 public:
  ServoCertificationProblem(const ServoIntervalModel& model, Box parameters,
                            ServoCandidate candidate, double safety);

  int state_dim() const override { return 3; }
  bool lyapunov_depends_on_parameters() const override {
    return cand_.kind == CandidateKind::kError;
  }
  int param_dim() const override { return params_.dim(); }
  Box param_box() const override { return params_; }
  Box search_box() const override;
  Box level_box(double c) const override;
  Box inner_box(double eps) const override;
  Interval lyapunov(const Box& z) override;
  Shell shell(const Box& z) override;
  Local local(const Box& z) override;
  // Quadratic V about the desired plane with s* taught (the equilibrium for every p).
  bool lyapunov_is_local_quadratic() const override {
    return cand_.kind == CandidateKind::kQuadratic && model_.taught();
  }
  Point point(const Eigen::VectorXd& z) override;
  Equilibrium equilibrium(const Box& region) override;
  // Shares the model (ServoIntervalModel is safe to evaluate from several threads).
  std::unique_ptr<CertificationProblem> clone() const override {
    return std::make_unique<ServoCertificationProblem>(*this);
  }

  const ServoCandidate& candidate() const { return cand_; }

 private:
  ServoBoxOptions box_options(bool jacobian) const;
  const ServoBox& evaluate(const Box& z, bool jacobian);
  // Width of z along k: absolute for the states, relative to the parameter box for parameters.
  double relative_width(const Box& z, int k) const;
  Eigen::VectorXd undefined_hint(const Box& z);
  const ServoIntervalModel& model_;
  Box params_;
  ServoCandidate cand_;
  double safety_;
  Eigen::Matrix3d P_error_;  // linearisation of V = |e|^2 (J_e' J_e), for its boxes
  Box cached_box_;
  ServoBox cached_;
  bool have_cache_ = false;
  bool cached_jacobian_ = false;
};

// Which P the quadratic candidate starts from (before --improve):
//   auto:   the centre's Lyapunov P (A' P + P A = -I at (x*, p_centre)) when it decays on every
//           sampled linearisation of the parameter box with a margin, else the robust P;
//   centre: the centre's Lyapunov P;
//   robust: the P minimising the worst decay rate over the sampled linearisations
//           (robust_lyapunov), kept only when it is better than the centre's.
//   sdp:    the P of the largest common decay rate of the sampled linearisations, by CSDP
//           (servo_lyapunov_shape.hpp, servo_sdp_P);
//   shape:  the largest level set {V <= 1} that decays at half that rate on every sampled
//           linearisation and holds no sampled point where the loop fails (a spot leaving the
//           image, or dV/dt >= 0), by CSDP (servo_shape_P).
// docs/certify.md section 8 has measurements: on corner cells of the target box "robust"
// certifies far larger levels than "auto" keeps.
enum class PChoice { kAuto, kCentre, kRobust, kSdp, kShape };
constexpr auto names_of(PChoice) {
  return names_in_order<PChoice>({"auto", "centre", "robust", "sdp", "shape"});
}

struct ServoCertifyOptions {
  CandidateKind kind = CandidateKind::kQuadratic;
  PChoice p_choice = PChoice::kAuto;
  bool improve = false;  // improve the quadratic P by NLopt before certifying
  CertifyOptions certify;
};

// A counterexample as the full-pose simulator sees it (counterexample_check.hpp).
struct CounterexampleCheck {
  bool confirmed = false;
  double V = std::numeric_limits<double>::quiet_NaN();     // V where the simulator confirmed it
  double Vdot = std::numeric_limits<double>::quiet_NaN();  // decrease: its dV/dt there
  std::string detail;                                      // what the simulator saw
};

struct ServoCertificate {
  std::string scenario_toml;  // the effective scenario (scenario_to_toml)
  std::vector<ServoParameterRange> parameters;
  ServoCandidate candidate;
  Eigen::Matrix3d linearisation = Eigen::Matrix3d::Zero();  // A = df/dx at (x*, p_centre)
  // How P was chosen: "lyapunov" (A' P + P A = -I at the centre), "robust_lyapunov" (a common
  // Lyapunov function of the linearisations over the parameter box), "+improved" (NLopt volume).
  std::string P_method;
  double decay_rate = 0.0;    // worst (dV/dt)/V of the linearisations over the parameter box
  double improve_gain = 1.0;  // estimated volume gain of the improved P (1: not improved)
  CertifyResult result;
  // result.counterexamples re-examined by the full-pose simulator, in the same order, and the
  // smallest V of a confirmed one (NaN: none confirmed).
  std::vector<CounterexampleCheck> counterexample_checks;
  double confirmed_bound = std::numeric_limits<double>::quiet_NaN();
  double seconds = 0.0;
  long parameter_boxes = 0;  // distinct parameter boxes met (stage cache misses)
};

// Throws ServoError for scenarios or parameters the interval evaluation refuses.
ServoCertificate certify_servo(const Scenario& scenario,
                               const std::vector<ServoParameterRange>& parameters,
                               const ServoCertifyOptions& options = {});

// certificate.json (format "slvs-certificate-1", docs/certify.md section 6): every number needed
// to re-evaluate the loop, doubles with 17 significant digits.
std::string certificate_json(const ServoCertificate& certificate);

// The claim in one paragraph.
std::string certificate_claim(const ServoCertificate& certificate);

}  // namespace slvs::inline verify
