// The check of the certifier's options a user sets (certify.hpp).
#include <slvs/verify/certify.hpp>

#include <cmath>

#include <slvs/parallel/analysis_error.hpp>

namespace slvs::inline verify {

void check_certify_options(const CertifyOptions& o) {
  if (!(o.budget_seconds > 0.0) || !std::isfinite(o.budget_seconds))
    throw AnalysisError("--budget: must be a positive number of seconds");
  if (o.work_budget < 0) throw AnalysisError("--max-boxes: must be > 0");
  if (o.threads < 0) throw AnalysisError("--threads: must be >= 0 (0: all cores)");
  if (o.level && (!(*o.level > 0.0) || !std::isfinite(*o.level)))
    throw AnalysisError("--level: must be > 0");
  if (o.level_fraction && !(*o.level_fraction > 0.0 && *o.level_fraction <= 1.0))
    throw AnalysisError("--cell-fraction: must be in (0, 1]");
  if (o.level && o.level_fraction)
    throw AnalysisError(
        "--level: a fixed level and a fraction of the falsification bound exclude each other");
  if (o.eps && (!(*o.eps > 0.0) || !std::isfinite(*o.eps)))
    throw AnalysisError("--eps: must be > 0");
}

}  // namespace slvs::inline verify
