// Whether the independent checker accepts a certificate, and why not (the checker's tests).
#pragma once

#include <nlohmann/json.hpp>

#include <stdexcept>
#include <string>

#include <slvs/checker/check_certificate.hpp>

namespace slvs::testing {

// Accepted: no exception (a malformed certificate throws) and every check passed; `why` is the
// first failure or the exception's message ("" when accepted). Stops at the first failure.
inline bool checker_accepts(const nlohmann::json& cert, std::string& why, CheckOptions o = {}) {
  o.stop_at_first_failure = true;
  o.progress = false;
  try {
    const CheckResult r = check_certificate(cert.dump(), o);
    why = r.ok ? "" : r.failures.empty() ? "failed" : r.failures[0];
    return r.ok;
  } catch (const std::runtime_error& e) {
    why = e.what();
    return false;
  }
}

}  // namespace slvs::testing
