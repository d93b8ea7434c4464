// Polynomial fields and their certificates (certify_polynomial.hpp).
#include <slvs/verify/certify_polynomial.hpp>

#include <chrono>
#include <cmath>
#include <stdexcept>

#include <slvs/verify/certify_json.hpp>

namespace slvs::inline verify {

PolynomialCertificate certify_polynomial(const PolynomialField& field, const Box& search,
                                         const Eigen::MatrixXd& P, const Eigen::VectorXd& center,
                                         const CertifyOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  PolynomialCertificate out{field, P, center, {}, 0.0};
  auto problem = VectorFieldProblem::make(field, search, Box(), P, center);
  out.result = certify(*problem, options);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

std::string polynomial_certificate_json(const PolynomialCertificate& cert) {
  using certificate_parts::mat;
  using certificate_parts::vec;
  nlohmann::ordered_json out;
  certificate_parts::put_head(out, cert.result);
  out["claim"] =
      "Every start x of the shell root with V(x) <= level converges to the centre under the "
      "polynomial field dx/dt = f(x) of system.field; V = (x - center)' P (x - center).";
  out["parameters"] = nlohmann::ordered_json::array();
  out["system"] = polynomial_field_json(cert.field);
  out["candidate"] = {{"kind", "quadratic"}, {"P", mat(cert.P)}, {"center", vec(cert.center)}};
  certificate_parts::put_result(out, cert.result);
  return out.dump(1) + "\n";
}

}  // namespace slvs::inline verify
