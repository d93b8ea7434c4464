#include <slvs/verify/polynomial_field.hpp>

#include <cmath>

#include <stdexcept>
#include <string>

namespace slvs::inline verify {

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

PolynomialFieldSpec polynomial_field_spec_from_json(const nlohmann::json& spec) {
  PolynomialFieldSpec out;
  if (!spec.is_object() || !spec.contains("system")) throw std::runtime_error("system: missing");
  out.field = polynomial_field_from_json(spec["system"]);
  const int n = out.field.states;
  auto vector = [&](const nlohmann::json& j, const std::string& name) {
    if (!j.is_array() || int(j.size()) != n)
      throw std::runtime_error(name + ": expected " + std::to_string(n) + " numbers");
    Eigen::VectorXd v(n);
    for (int i = 0; i < n; ++i) {
      if (!j[i].is_number() || !std::isfinite(j[i].get<double>()))
        throw std::runtime_error(name + ": expected finite numbers");
      v(i) = j[i].get<double>();
    }
    return v;
  };
  const nlohmann::json& cand = spec.value("candidate", nlohmann::json::object());
  const nlohmann::json& rows = cand.value("P", nlohmann::json::array());
  if (!rows.is_array() || int(rows.size()) != n)
    throw std::runtime_error("candidate.P: expected " + std::to_string(n) + " rows");
  out.P.resize(n, n);
  for (int i = 0; i < n; ++i) out.P.row(i) = vector(rows[i], "candidate.P").transpose();
  out.center = vector(cand.value("center", nlohmann::json()), "candidate.center");
  const nlohmann::json& search = spec.value("search", nlohmann::json::object());
  out.lower = vector(search.value("lower", nlohmann::json()), "search.lower");
  out.upper = vector(search.value("upper", nlohmann::json()), "search.upper");
  if (!(out.lower.array() < out.upper.array()).all())
    throw std::runtime_error("search: lower not below upper");
  return out;
}

}  // namespace slvs::inline verify
