// Polynomial vector fields dx/dt = f(x), x in R^n, each f_i a sum of terms
// a * x_1^e_1 ... x_n^e_n (a a double, e_j >= 0 integers); no parameters, no validity condition.
// The known answers of the certifier and of its checker (docs/certify.md section 6), and their
// JSON form, which certificates of kind "polynomial" carry and the checker reads.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <vector>

namespace slvs::inline verify {

struct PolynomialTerm {
  double coefficient = 0.0;
  std::vector<int> exponents;  // one per state
};

struct PolynomialField {
  int states = 0;
  std::vector<std::vector<PolynomialTerm>> components;  // f_i = sum of its terms

  // f(x) for any scalar with + and * (double, Interval, autodiff); p is unused.
  template <class T>
  Eigen::Matrix<T, -1, 1> operator()(const Eigen::Matrix<T, -1, 1>& x,
                                     const Eigen::Matrix<T, -1, 1>& /*p*/) const {
    Eigen::Matrix<T, -1, 1> f(components.size());
    for (std::size_t i = 0; i < components.size(); ++i) {
      T sum = T(0.0);
      for (const PolynomialTerm& t : components[i]) {
        T term = T(t.coefficient);
        for (int j = 0; j < states; ++j)
          for (int k = 0; k < t.exponents[j]; ++k) term = term * x(j);
        sum = sum + term;
      }
      f(i) = sum;
    }
    return f;
  }
};

// dx/dt = -x + x^3: with V = x^2, dV/dt = -2 x^2 (1 - x^2) < 0 exactly on 0 < |x| < 1, so every
// level c < 1 is certifiable and none >= 1.
PolynomialField cubic_field();
// Parrilo's thesis (2000), example 7.2: dx/dt = -x + y, dy/dt = 0.1 x - 2 y - x^2 - 0.1 x^3;
// with V = x^2 + y^2 the largest level with dV/dt < 0 on {0 < V <= c} is about 2.66673^2.
PolynomialField parrilo_field();

// The input of `slvs certify-field` (docs/certify.md section 6):
//   {"system": {"kind": "polynomial", ...}, "candidate": {"P": [[...]], "center": [...]},
//    "search": {"lower": [...], "upper": [...]}}
// the field, the candidate V = (x - center)' P (x - center) and the search box, with n-vectors
// and an n x n P of finite numbers and lower < upper. Throws std::runtime_error naming the field.
struct PolynomialFieldSpec {
  PolynomialField field;
  Eigen::MatrixXd P;
  Eigen::VectorXd center, lower, upper;
};
PolynomialFieldSpec polynomial_field_spec_from_json(const nlohmann::json& spec);

// {"kind": "polynomial", "states": n, "field": [[{"coefficient": a, "exponents": [..]}, ..], ..]}.
nlohmann::ordered_json polynomial_field_json(const PolynomialField& field);
// Throws std::runtime_error naming the field ("system.field[1][0].exponents: ...").
PolynomialField polynomial_field_from_json(const nlohmann::json& system);

}  // namespace slvs::inline verify
