// What slvs scan and slvs decode write (scan_output.hpp).
#include "scan_output.hpp"

#include <cmath>
#include <cstdio>

#include <slvs/coded/scan_files.hpp>
#include <slvs/scenario/scenario_toml.hpp>
#include <slvs/vision/render.hpp>

#include "json_output.hpp"

namespace slvs::cli {

nlohmann::ordered_json scan_summary_json(const ScanSystem& system, const ScanResult& r,
                                         double error_scale_mm) {
  const ScanSummary& s = r.summary;
  const PatternTraits& t = s.traits;
  nlohmann::ordered_json j;
  j["scenario"] = system.scenario.name;
  j["pattern"] = to_string(s.pattern);
  j["frames"] = s.frames;
  j["points"] = s.points;
  j["coverage"] = json_number(s.coverage);
  j["wrong_codes"] = json_number(s.wrong_codes);
  j["rms_error_mm"] = json_number(s.rms_error_mm);
  j["max_error_mm"] = json_number(s.max_error_mm);
  j["projector_width"] = s.projector_width;
  j["projector_height"] = s.projector_height;
  j["seconds"] = json_number(s.seconds);
  j["decode_seconds"] = json_number(s.decode_seconds);
  j["ground_truth"] = s.has_truth;
  j["decoded_pixels"] = s.decoded;
  j["ill_conditioned"] = s.ill_conditioned;
  j["lit_pixels"] = s.has_truth ? nlohmann::ordered_json(s.lit_pixels) : nlohmann::ordered_json();
  j["wrong_code_count"] = s.has_truth ? nlohmann::ordered_json(s.wrong) : nlohmann::ordered_json();
  j["median_error_mm"] = json_number(s.median_error_mm);
  j["rms_error_all_mm"] = json_number(s.rms_error_all_mm);
  j["error_png_scale_mm"] = json_number(s.has_truth ? error_scale_mm : NAN);
  j["camera_width"] = system.model_camera.width;
  j["camera_height"] = system.model_camera.height;
  j["traits"] = {{"axes", to_string(t.axes)},
                 {"colour", t.colour},
                 {"one_shot", t.one_shot},
                 {"dense", t.dense},
                 {"code_width_u", json_number(t.code_width_u)},
                 {"code_width_v", json_number(t.code_width_v)}};
  j["definitions"] = {
      {"points", "correspondences triangulated by the nominal camera and projector"},
      {"coverage", "points / camera pixels the true projector lights"},
      {"wrong_codes",
       "decoded pixels not lit, or farther than one code width from the true projector "
       "coordinate, over decoded pixels"},
      {"rms_error_mm",
       "3D error of the correct codes against the true surface point at the "
       "pixel centre"},
      {"seconds", "wall-clock time of generating, rendering, decoding and triangulating"}};
  return j;
}

void write_scan_results(CommandOutputs& outputs, const ScanSystem& system, const ScanResult& r) {
  double scale_mm = NAN;
  const cv::Mat error_map = error_map_image(r, &scale_mm);
  outputs.write("correspondences.csv", correspondences_csv(r));
  outputs.write("points.ply", points_ply(r));
  outputs.write(
      "decoded.png",
      encode_png(decoded_map_image(r, system.pattern.width, system.pattern.height), "scan"));
  if (r.summary.has_truth) outputs.write("error.png", encode_png(error_map, "scan"));
  outputs.write("summary.json", scan_summary_json(system, r, scale_mm).dump(2) + "\n");
  outputs.write("scenario.toml", scenario_to_toml(system.scenario));
}

std::string scan_summary_line(const ScanResult& r) {
  const ScanSummary& s = r.summary;
  char line[512];
  if (s.has_truth)
    std::snprintf(line, sizeof line,
                  "%s: %d frames, %ld points (coverage %.3f), wrong codes %.4f, error rms %.3f mm "
                  "max %.3f mm, %.2f s",
                  to_string(s.pattern), s.frames, s.points, s.coverage, s.wrong_codes,
                  s.rms_error_mm, s.max_error_mm, s.seconds);
  else
    std::snprintf(line, sizeof line, "%s: %d frames, %ld decoded pixels, %ld points, %.2f s",
                  to_string(s.pattern), s.frames, s.decoded, s.points, s.seconds);
  return line;
}

}  // namespace slvs::cli
