// A coded structured-light scan of a scenario: the true projector lights the surface with a
// pattern, the true camera captures it (coded/pattern_render.hpp), the pattern's decoder turns the
// frames into projector coordinates (coded/pattern.hpp), and the NOMINAL camera and projector
// (what a calibration would give) triangulate them (coded/triangulate.hpp). The ground truth of
// the renderer judges every correspondence (docs/coded_light.md).
//
// Frames: the camera is at the scenario's initial pose (task.initial_position,
// task.initial_rotation_deg, world-from-camera), the surface is [surface] (world), the projector
// is [projector] (camera frame). Truth = nominal + [errors] (projector_* and the camera's
// fx_scale ... v0_offset), as for the servo system.
//
// Judging a correspondence at camera pixel (c, r) (its centre (c + 0.5, r + 0.5)):
//   - wrong code: the pixel is not lit in the truth, or |u - u_true| > code_width_u (or the same
//     for v when rows are coded), code widths from PatternTraits;
//   - error: |X - X_true| (mm), X triangulated from the decoded coordinates with the nominal
//     models, X_true the surface point seen at the pixel centre; statistics over the correct codes
//     (a wrong code's error says which code was read, not how accurate the method is).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include <slvs/coded/pattern.hpp>
#include <slvs/coded/pattern_render.hpp>
#include <slvs/coded/projector.hpp>
#include <slvs/scenario/scenario.hpp>

namespace slvs::inline coded {

// Everything a scan needs, from a scenario.
struct ScanSystem {
  Scenario scenario;
  PatternScene truth;                   // true camera, true projector, camera pose, surface
  PinholeCamera<double> model_camera;   // nominal: decoding and triangulation
  Projector<double> model_projector;    // nominal
  PatternOptions pattern;               // the [projector] size, [scan] axes and options
  std::shared_ptr<const Pattern> code;  // scan.pattern built from `pattern`, once
  PatternRenderOptions render;          // the [scan] radiometry
};

// The [projector] table as a Projector (nominal) and with the [errors] applied (truth).
Projector<double> projector_from(const ProjectorConfig& projector);
Projector<double> true_projector_from(const ProjectorConfig& projector, const ErrorsConfig& errors);

// Builds the scan of a (validated) scenario. Throws std::invalid_argument naming the key: a
// colour pattern with scan.camera = "grey", bad pattern or render options, the projector that
// does not see the surface (only checked when the renderer is built, by run_scan).
ScanSystem build_scan_system(const Scenario& scenario);

// One decoded camera pixel.
struct ScanCorrespondence {
  int cam_col = 0, cam_row = 0;  // camera pixel indices (centre at + 0.5)
  double u = 0.0, v = 0.0;       // decoded projector coordinates (v NaN when rows are not coded)
  double confidence = 0.0;
  bool triangulated = false;                        // the nominal models gave a point
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  // camera frame, m
  // Ground truth (scan only; NaN / false for decode).
  double true_u = 0.0, true_v = 0.0;
  bool lit = false;
  bool wrong_code = false;
  double error_mm = 0.0;  // |point - true point| when triangulated and lit
};

struct ScanSummary {
  PatternKind pattern = PatternKind::kGray;
  int frames = 0;
  int projector_width = 0, projector_height = 0;
  long decoded = 0;          // camera pixels with a decoded code
  long points = 0;           // triangulated points
  long lit_pixels = 0;       // camera pixel centres the projector lights (truth)
  double coverage = 0.0;     // points / lit_pixels
  double wrong_codes = 0.0;  // fraction of decoded pixels with a wrong code
  long wrong = 0;
  // Single-axis triangulations refused because |depth_per_pixel| > scan.max_depth_per_pixel.
  long ill_conditioned = 0;
  double rms_error_mm = 0.0, max_error_mm = 0.0, median_error_mm = 0.0;  // correct codes
  double rms_error_all_mm = 0.0;  // every triangulated lit point, wrong codes included
  double seconds = 0.0;           // wall-clock time of rendering + decoding + triangulation
  double decode_seconds = 0.0;    // decoding alone
  bool has_truth = true;
  PatternTraits traits;  // of the pattern decoded
};

struct ScanResult {
  std::vector<cv::Mat> patterns;  // projector images, projection order
  std::vector<cv::Mat> frames;    // captured camera frames, same order
  DecodedMap decoded;
  std::vector<ScanCorrespondence> correspondences;  // row-major over the camera pixels
  PatternTruth truth;                               // empty for decode_frames
  ScanSummary summary;
};

// Renders, decodes, triangulates and judges with system.code. Throws std::invalid_argument.
ScanResult run_scan(const ScanSystem& system);

// Decodes frames of a real camera (no truth) with the system's pattern and nominal models.
// Throws std::invalid_argument on frames of the wrong count, size or type.
ScanResult decode_frames(const ScanSystem& system, std::vector<cv::Mat> frames);

}  // namespace slvs::inline coded
