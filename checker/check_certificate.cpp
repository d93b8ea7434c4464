// The independent certificate checker (check_certificate.hpp): reads the certificate, builds the
// system it names with the checker's own rules (check_systems.hpp), and checks every claim
// (check_common.hpp).
#include <slvs/checker/check_certificate.hpp>

#include <chrono>
#include <cmath>

#include <slvs/checker/check_cells.hpp>
#include <slvs/checker/check_common.hpp>
#include <slvs/checker/check_systems.hpp>

namespace slvs::inline checker {
namespace {

// Every number of the document is finite, those the proof does not read included (an overflowing
// literal such as 1e999 is read as an infinity). The path is built only to name a failure.
bool all_finite(const detail::json& j) {
  if (j.is_number_float()) return std::isfinite(j.get<double>());
  if (j.is_array() || j.is_object())
    for (const auto& v : j)
      if (!all_finite(v)) return false;
  return true;
}

void require_finite(const detail::json& j, const std::string& path) {
  if (all_finite(j)) return;
  if (j.is_number_float()) detail::bad(path + ": not a finite number");
  if (j.is_array())
    for (std::size_t i = 0; i < j.size(); ++i)
      require_finite(j[i], path + "[" + std::to_string(i) + "]");
  if (j.is_object())
    for (auto it = j.begin(); it != j.end(); ++it)
      require_finite(it.value(), path + "." + it.key());
}

// One "slvs-certificate-1" certificate, already parsed and checked for finite numbers.
CheckResult check_single(const detail::json& j, const CheckOptions& options) {
  using namespace detail;
  if (!j.is_object() || field(j, "format", "") != "slvs-certificate-1")
    bad("format: expected \"slvs-certificate-1\"");
  if (auto failed = unless_certified(j)) return *failed;
  CheckResult res;
  const json& system = field(j, "system", "");
  const json& kind = field(system, "kind", "system.");
  if (!kind.is_string() || (kind != "servo_planar" && kind != "polynomial"))
    bad("system.kind: expected \"servo_planar\" or \"polynomial\"");
  res.system = kind.get<std::string>();
  CBox parameter_box;
  std::unique_ptr<CheckedSystem> checked;
  if (kind == "polynomial") {
    checked = make_polynomial_system(j, parameter_box);
  } else {
    std::vector<std::string> refusals;
    checked = make_servo_system(j, options, parameter_box, refusals);
    if (!checked) {
      res.failed = long(refusals.size());
      for (const std::string& r : refusals) res.failures.push_back("not covered: " + r);
      return res;
    }
  }
  const std::string system_name = res.system;
  res = check_claims(*checked, j, parameter_box, options);
  res.system = system_name;
  return res;
}

}  // namespace

CheckResult check_certificate(const std::string& text, const CheckOptions& options) {
  using namespace detail;
  const auto t0 = std::chrono::steady_clock::now();
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {  // a syntax error, or a number that overflows
    bad(std::string("not JSON: ") + e.what());
  }
  const json* format = j.is_object() && j.contains("format") ? &j["format"] : nullptr;
  if (!format || (*format != "slvs-certificate-1" && *format != "slvs-cell-certificate-1"))
    bad("format: expected \"slvs-certificate-1\" or \"slvs-cell-certificate-1\"");
  require_finite(j, "certificate");
  CheckResult res =
      *format == "slvs-certificate-1"
          ? check_single(j, options)
          : check_cells(j, options, [&](const json& cell) { return check_single(cell, options); });
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace slvs::inline checker
