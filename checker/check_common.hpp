// The independent checker's common part (internal to check_certificate, check_certificate.hpp):
// reading a certificate's numbers and trees, the quadratic V, the positive-definiteness test and
// the claims of each leaf, over any system that provides MPFI enclosures of its vector field.
//
// The claims, for V(x) = (x - x*)' P (x - x*) with levels c and eps, a shell tree over B x P and
// a local tree over H x P (B, H boxes of states, P the parameter box):
//   shell leaf  outside   V > c on the leaf
//               inner     its states in H, and V < eps (unless eps >= c: then the local tree
//                         proves the whole level set)
//               decrease  dV/dt < 0, every validity margin > 0, and V > eps or its states in H
//   local leaf  local     V > eps on it, or the loop valid and -(P J + J' P)/2 positive definite
//               outside   V > eps on it
// Verdicts are parsed into one enum per tree: any other string, or a verdict of the other tree,
// rejects the certificate. A leaf whose claim fails as a whole is bisected (the pieces must all
// pass: the claims are pointwise). The structure: each tree tiles its root, its listed boxes are
// its leaves, every shell leaf touching the state boundary of B is outside, H lies in B, V's
// centre is the system's equilibrium and lies in H, V > eps on the faces of H.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <slvs/checker/check_certificate.hpp>
#include <slvs/checker/mpfi_interval.hpp>

namespace slvs::inline checker::detail {

using MI = MpfiInterval;
using json = nlohmann::json;
using MatI = Eigen::Matrix<MI, Eigen::Dynamic, Eigen::Dynamic>;
using VecI = Eigen::Matrix<MI, Eigen::Dynamic, 1>;

// Throws std::runtime_error("certificate: " + what): a malformed certificate (exit 2 in the CLI).
[[noreturn]] void bad(const std::string& what);
const json& field(const json& j, const char* key, const std::string& where);
// A finite number (NaN and infinities are malformed).
double number(const json& j, const std::string& name);
Eigen::VectorXd vector_of(const json& j, const std::string& name, int n = -1);
Eigen::MatrixXd matrix_of(const json& j, const std::string& name, int rows, int cols);

struct CBox {
  Eigen::VectorXd lo, hi;
  int dim() const { return int(lo.size()); }
  Eigen::VectorXd mid() const;
  MI operator[](int k) const { return MI(lo(k), hi(k)); }
};
std::string box_text(const CBox& b);

// A parameter box as written: [{key, lower, upper}, ...] at `name` (e.g. "parameters" or
// "cell 3.parameters"): each key a string, each bound a finite number, lower <= upper. The keys
// in order go to `keys`.
CBox read_parameter_box(const json& params, const std::string& name,
                        std::vector<std::string>& keys);

enum class ShellVerdict { kOutside, kInner, kDecrease };
enum class LocalVerdict { kLocal, kOutside };
std::optional<ShellVerdict> parse_shell_verdict(const std::string& text);
std::optional<LocalVerdict> parse_local_verdict(const std::string& text);

// A tree as written: preorder, a leaf is a verdict string, an internal node [dim, value] (lower
// child first), and "boxes": [verdict, lower, upper] per leaf, in order.
struct TreeLeaf {
  CBox box;
  std::string verdict;
};
struct ReadTree {
  CBox root;
  std::vector<TreeLeaf> leaves;
  std::vector<std::string> failures;  // listed boxes that are not the tree's leaves
};
ReadTree read_tree(const json& tree, const std::string& name, int dim);

// Enclosures over a box z = (x, p) of a system's loop, from one method.
struct Enclosure {
  bool defined = false;
  bool valid = false;  // every validity margin certainly > 0
  MI Vdot;             // with want_vdot
  MatI J;              // n x n, df/dx, with want_jacobian
  VecI f;              // n: f over the box
};

// The double-precision oracle's value at a point: from code other than the enclosures' (the
// full-pose simulator for the servo), with its own error bound per component of f.
struct Sample {
  bool defined = false;
  bool valid = false;
  Eigen::VectorXd f;
  double tolerance = 0.0;
  std::string why;  // when not defined
};

// A system the checker re-verifies. Must be safe to call from several threads.
class CheckedSystem {
 public:
  virtual ~CheckedSystem() = default;
  virtual int states() const = 0;
  virtual int parameters() const = 0;
  // The equilibrium V must be centred on (the same for every p).
  virtual Eigen::VectorXd equilibrium() const = 0;
  // Methods of enclosure, each sound on its own; a claim holds when one of them proves each of
  // its parts.
  virtual int methods() const = 0;
  virtual Enclosure enclose(const CBox& z, int method, bool want_vdot, bool want_jacobian) = 0;
  virtual Sample sample(const Eigen::VectorXd& z) = 0;
  // Proves the equilibrium over each parameter box (f(x*; p) = 0); failures, empty when proved.
  virtual std::vector<std::string> check_equilibrium(const std::vector<CBox>& parameter_boxes) = 0;
};

struct Quadratic {
  Eigen::MatrixXd P;
  Eigen::VectorXd center;
};

// V over the states of b (natural form intersected with the mean-value form, clipped at 0).
MI quadratic_V(const Quadratic& V, const CBox& b);
// dV/dt = 2 (x - x*)' P f as an MPFI expression of enclosures (natural form).
MI quadratic_Vdot(const Quadratic& V, const CBox& b, const VecI& f);
// -(P J + J' P) / 2.
MatI negated_symmetric_part(const Eigen::MatrixXd& P, const MatI& J);
// Every symmetric matrix in S is positive definite (Rohn's bound after a congruence, else
// midpoint-radius, else interval Cholesky of S).
bool positive_definite(const MatI& S);

// Before any proof, on each worker thread: MPFI's directed rounding gives 1/3 a strict enclosure
// and (1/3) * 3 an enclosure of 1 that is not a point. Returns "" or why not.
std::string rounding_self_test();

// A certificate whose verdict is not "certified" is not checked further: the failed result
// saying so, else nothing. Throws (bad()) when the verdict is not a string.
std::optional<CheckResult> unless_certified(const json& certificate);

// Everything after the system is built: the candidate, levels, trees, structure, every leaf's
// claim (in parallel), the samples and the equilibrium. `parameter_box` is the certificate's.
CheckResult check_claims(CheckedSystem& system, const json& certificate, const CBox& parameter_box,
                         const CheckOptions& options);

}  // namespace slvs::inline checker::detail
