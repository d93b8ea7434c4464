// The files of a scan (slvs scan, slvs decode; docs/coded_light.md): the correspondences as CSV,
// the points as PLY, the decoded map and the error map as images.
#pragma once

#include <opencv2/core.hpp>
#include <string>

#include <slvs/coded/scan.hpp>

namespace slvs::inline coded {

// One row per decoded camera pixel, row-major:
//   cam_col, cam_row        camera pixel indices (its centre is at + 0.5)
//   proj_col, proj_row      decoded projector coordinates (projector pixels, pixel i covers
//                           [i, i + 1)); empty when that axis is not coded
//   confidence              in [0, 1]
//   x, y, z                 the triangulated point, camera frame, m; empty when triangulation
//                           failed
// and with the ground truth (slvs scan):
//   true_proj_col, true_proj_row   the truth at the pixel centre; empty when not lit
//   error_mm                |point - true point|; empty when not triangulated or not lit
//   wrong_code              0 or 1 (coded/scan.hpp)
std::string correspondences_csv(const ScanResult& result);

// ASCII PLY of the triangulated points (camera frame, m), with their confidence.
std::string points_ply(const ScanResult& result);

// The decoded map: projector u_p (and v_p when rows are coded) as colours over the camera frame,
// black where nothing was decoded (CV_8UC3). Sparse patterns show their features as dots.
cv::Mat decoded_map_image(const ScanResult& result, int projector_width, int projector_height);

// The error map: the 3D error of each correct code, 0 (blue) .. max(1 mm, the 99th percentile)
// (red); wrong codes in white, nothing decoded black (CV_8UC3). Without ground truth: nothing.
// `scale_mm` (when given) receives the error shown in red.
cv::Mat error_map_image(const ScanResult& result, double* scale_mm = nullptr);

}  // namespace slvs::inline coded
