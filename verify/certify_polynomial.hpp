// Polynomial vector fields (polynomial_field.hpp), certified and written as certificates the
// independent checker reads (system kind "polynomial", docs/certify.md section 6). The candidate
// is quadratic, V = (x - x*)' P (x - x*), with f(x*) = 0 (proved exactly by the certifier and the
// checker).
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include <slvs/verify/certify.hpp>
#include <slvs/verify/polynomial_field.hpp>

namespace slvs::inline verify {

struct PolynomialCertificate {
  PolynomialField field;
  Eigen::MatrixXd P;
  Eigen::VectorXd center;
  CertifyResult result;
  double seconds = 0.0;
};

// certify() on the field (VectorFieldProblem) with V = (x - center)' P (x - center), the
// falsification over `search`.
PolynomialCertificate certify_polynomial(const PolynomialField& field, const Box& search,
                                         const Eigen::MatrixXd& P, const Eigen::VectorXd& center,
                                         const CertifyOptions& options);
std::string polynomial_certificate_json(const PolynomialCertificate& certificate);

}  // namespace slvs::inline verify
