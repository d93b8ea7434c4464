// Polynomial fields and their certificates (certify_polynomial.hpp).
#include <slvs/analysis/certify_polynomial.hpp>

#include <chrono>
#include <cmath>
#include <stdexcept>

#include <slvs/analysis/certify_json.hpp>

namespace slvs {

PolynomialField cubic_field() {
  return {1, {{{-1.0, {1}}, {1.0, {3}}}}};
}

PolynomialField parrilo_field() {
  return {2,
          {{{-1.0, {1, 0}}, {1.0, {0, 1}}},
           {{0.1, {1, 0}}, {-2.0, {0, 1}}, {-1.0, {2, 0}}, {-0.1, {3, 0}}}}};
}

nlohmann::ordered_json polynomial_field_json(const PolynomialField& field) {
  nlohmann::ordered_json comps = nlohmann::ordered_json::array();
  for (const auto& c : field.components) {
    nlohmann::ordered_json terms = nlohmann::ordered_json::array();
    for (const auto& t : c)
      terms.push_back({{"coefficient", t.coefficient}, {"exponents", t.exponents}});
    comps.push_back(terms);
  }
  return {{"kind", "polynomial"}, {"states", field.states}, {"field", comps}};
}

namespace {
[[noreturn]] void fail(const std::string& what) {
  throw std::runtime_error("system." + what);
}
}  // namespace

PolynomialField polynomial_field_from_json(const nlohmann::json& system) {
  PolynomialField f;
  if (!system.is_object() || !system.contains("states") || !system["states"].is_number_integer())
    fail("states: expected an integer");
  const long n = system["states"].get<long>();
  if (n < 1 || n > 8) fail("states: expected 1 to 8");
  f.states = int(n);
  if (!system.contains("field") || !system["field"].is_array() || long(system["field"].size()) != n)
    fail("field: expected one array of terms per state");
  for (std::size_t i = 0; i < system["field"].size(); ++i) {
    const auto& terms = system["field"][i];
    const std::string at = "field[" + std::to_string(i) + "]";
    if (!terms.is_array() || terms.size() > 256) fail(at + ": expected an array of terms");
    std::vector<PolynomialTerm> comp;
    for (std::size_t k = 0; k < terms.size(); ++k) {
      const auto& t = terms[k];
      const std::string tk = at + "[" + std::to_string(k) + "]";
      if (!t.is_object() || !t.contains("coefficient") || !t["coefficient"].is_number())
        fail(tk + ".coefficient: expected a number");
      PolynomialTerm term;
      term.coefficient = t["coefficient"].get<double>();
      if (!std::isfinite(term.coefficient)) fail(tk + ".coefficient: not finite");
      if (!t.contains("exponents") || !t["exponents"].is_array() ||
          long(t["exponents"].size()) != n)
        fail(tk + ".exponents: expected one integer per state");
      for (const auto& e : t["exponents"]) {
        if (!e.is_number_integer() || e.get<long>() < 0 || e.get<long>() > 16)
          fail(tk + ".exponents: expected integers from 0 to 16");
        term.exponents.push_back(int(e.get<long>()));
      }
      comp.push_back(std::move(term));
    }
    f.components.push_back(std::move(comp));
  }
  return f;
}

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

}  // namespace slvs
