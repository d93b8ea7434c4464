// What slvs scan and slvs decode write (docs/coded_light.md, docs/cli.md): correspondences.csv,
// points.ply, decoded.png, error.png (scan only), summary.json, scenario.toml.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include <slvs/coded/scan.hpp>

#include "command_options.hpp"

namespace slvs::cli {

// summary.json: pattern, frames, points, coverage, wrong_codes, rms_error_mm, max_error_mm,
// projector_width, projector_height, seconds, and the details (null where there is no truth).
nlohmann::ordered_json scan_summary_json(const ScanSystem& system, const ScanResult& result,
                                         double error_scale_mm);

// Writes the files common to scan and decode into `outputs` (not committed).
void write_scan_results(CommandOutputs& outputs, const ScanSystem& system,
                        const ScanResult& result);

// The summary line printed on stdout.
std::string scan_summary_line(const ScanResult& result);

}  // namespace slvs::cli
