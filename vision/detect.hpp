// Laser-spot detection in a grey image and association of each spot to its laser
// (docs/images.md).
//
// Algorithm, per frame (CV_8UC1, the model camera's size):
//   1. noise: sigma from the median absolute difference of horizontally adjacent pixels on every
//      16th row (interpolated in the integer histogram), unless DetectorOptions::noise_sigma
//      is given; threshold T = max(min_contrast, threshold_sigmas * sigma, clutter_factor * the
//      median over the tiles of (tile maximum - tile mean)) (the last term follows texture);
//   2. candidates: the mean of each block x block tile, then its minimum over the 3 x 3
//      neighbouring tiles (a spot or a small blob cannot raise it), is a coarse background; tiles
//      whose maximum exceeds it by T are candidates (one pass over the image);
//   3. candidate tiles (dilated by one tile) are grouped into rectangles; inside them the
//      background is the morphological opening (opening x opening square: it removes features
//      narrower than that and follows shading, texture and silhouettes), and pixels of the top-hat
//      (image - opening) above T are labelled by cv::connectedComponentsWithStats (8-connected);
//   4. association: each blob's centroid is compared with every laser's epipolar segment, the
//      image through the MODEL camera of the model ray O + mu u, mu in [mu_min, mu_max] (a
//      polyline, so lens distortion is followed). Blobs farther than gate from every segment are
//      rejected ("off_epipolar"). Among the assignments of at most one blob per laser and one
//      laser per blob that match the most lasers, the one with the smallest summed distance wins;
//      a laser is "ambiguous" (no pixel) when another such assignment, costing at most
//      ambiguity_margin more, gives it a different blob (or none): a second blob near its segment,
//      or one blob that could be either of two lasers. The default margin is infinite: a laser is
//      reported "ok" only when every admissible assignment agrees on its blob, so the result
//      does not depend on the spots lying closer to their lines than stray blobs (a misaligned
//      sensor puts them tens of pixels away);
//   5. sub-pixel position of each associated blob over a padded ROI (bounding box + pad, pad
//      growing with the blob): a background plane fitted on the ROI's outer ring is subtracted,
//      then either the grey-weighted centroid (CentroidMethod::kMoments) or, by default, a
//      least-squares fit of an elliptical Gaussian + constant (Levenberg-Marquardt, started from
//      the moments; saturated pixels left out) (CentroidMethod::kGaussianFit). The moments are
//      unbiased but noise-limited; the fit reaches about the Cramer-Rao bound (docs/images.md);
//   6. per laser status: ok; missing (no blob within the gate); ambiguous; cut_by_border (the
//      blob touches the image border: its centroid is biased); saturated (a pixel at
//      saturation_level: the position comes from the unsaturated pixels and may be biased).
// Tracking (detect(image, &previous)): when every laser of the previous frame has a pixel, only
// blobs within track_radius of that pixel are candidates for that laser (stray blobs elsewhere are
// ignored, listed with reason "outside_track"). If that leaves a laser without a blob, the frame
// is associated again without tracking when `reacquire` (DetectionResult::tracked says which),
// else that laser is missing (a servo loop should not jump to a blob far from the last spot).
// Pixel convention: pixel (i, j) covers [i, i + 1) x [j, j + 1) (render.hpp, PinholeCamera).
#pragma once

#include <Eigen/Core>
#include <limits>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include <slvs/model/camera.hpp>
#include <slvs/model/enum_names.hpp>
#include <slvs/model/laser.hpp>

namespace slvs::inline vision {

enum class DetectionStatus { kOk, kMissing, kAmbiguous, kCutByBorder, kSaturated };
constexpr auto names_of(DetectionStatus) {
  return names_in_order<DetectionStatus>(
      {"ok", "missing", "ambiguous", "cut_by_border", "saturated"});
}

enum class CentroidMethod { kMoments, kGaussianFit };

struct DetectorOptions {
  double noise_sigma = 0.0;       // grey levels; 0 = estimate from the image
  double threshold_sigmas = 6.0;  // T = max(min_contrast, threshold_sigmas * sigma)
  double min_contrast = 15.0;     // grey levels above the background
  double clutter_factor = 2.0;    // T >= this x the median over tiles of (max - mean); 0 = off
  int block = 16;                 // background tile size, pixels
  int opening = 11;               // morphological opening (square, odd size), pixels
  int min_area = 2;               // pixels above T (single hot or noisy pixels are no spots)
  int max_area = 600;             // larger blobs are not laser spots
  int pad = 3;                    // minimum ROI padding around the blob's bounding box, pixels
  CentroidMethod centroid = CentroidMethod::kGaussianFit;
  double mu_min = 0.15;  // m, along each model laser: the plausible range of spots
  double mu_max = 3.0;   // m
  // px, maximum distance of a spot to its epipolar segment: covers the calibration error (a
  // sensor rotated by 1 deg moves spots by ~14 px at f = 800 px; misaligned_robust.toml needs 50).
  double gate = 20.0;
  // px, see step 4; infinite (default): any other admissible assignment makes a laser ambiguous.
  double ambiguity_margin = std::numeric_limits<double>::infinity();
  double track_radius = 25.0;  // px, tracking window around the previous detection
  int saturation_level = 255;
};

// Checks the options; throws std::invalid_argument naming the field.
void validate_detector_options(const DetectorOptions& options);

// Image of a model laser's ray for mu in [mu_min, mu_max], through the model camera (pixels).
struct EpipolarSegment {
  std::vector<Eigen::Vector2d> polyline;  // from mu_min to mu_max; empty if never in front
  double distance(const Eigen::Vector2d& px) const;  // to the polyline; +inf if empty
};

std::vector<EpipolarSegment> epipolar_segments(const PinholeCamera<double>& model_camera,
                                               const LaserSensor<double>& model_sensor,
                                               double mu_min, double mu_max, int samples = 64);

struct Blob {
  cv::Rect box;                                        // bounding box of the pixels above threshold
  int area = 0;                                        // pixels above threshold
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();  // of the binary blob (px)
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();     // sub-pixel position (after refinement)
  Eigen::Vector2d moments_pixel = Eigen::Vector2d::Zero();  // grey-weighted centroid (px)
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();     // spot shape, px^2 (fit or moments)
  double peak = 0.0;        // maximum grey level minus the local background
  double background = 0.0;  // local background at the blob (plane fit), grey levels
  double flux = 0.0;        // background-subtracted sum over the ROI
  int saturated_pixels = 0;
  bool touches_border = false;
  bool refined = false;        // the sub-pixel step ran (associated blobs only)
  bool fit_converged = false;  // kGaussianFit: LM converged (else pixel = moments)
  double fit_rms = 0.0;        // grey levels, residual of the fit
};

enum class BlobRejection {
  kTooSmall,
  kTooLarge,
  kOffEpipolar,
  kUnassigned,
  kAmbiguous,
  kOutsideTrack
};
constexpr auto names_of(BlobRejection) {
  return names_in_order<BlobRejection>(
      {"too_small", "too_large", "off_epipolar", "unassigned", "ambiguous", "outside_track"});
}

struct RejectedBlob {
  Blob blob;
  BlobRejection reason = BlobRejection::kOffEpipolar;
  int nearest_laser = -1;  // 0-based
  double distance = 0.0;   // to that laser's segment, px
};

struct LaserDetection {
  DetectionStatus status = DetectionStatus::kMissing;
  std::optional<Eigen::Vector2d> pixel;  // ok, cut_by_border, saturated
  std::optional<Blob> blob;
  double epipolar_distance = 0.0;  // of the pixel to the segment, px (NaN without one)
  int candidates = 0;              // blobs within the gate
  std::string detail;              // why, for a status other than ok
};

struct DetectionResult {
  std::vector<LaserDetection> lasers;  // one per model laser
  std::vector<RejectedBlob> rejected;
  double noise_sigma = 0.0;  // used (estimated or given)
  double threshold = 0.0;    // T (grey levels above the background)
  bool tracked = false;      // the tracking windows were used
  int blobs = 0;             // connected components found

  // Every laser ok (or saturated when accept_saturated).
  bool usable(bool accept_saturated = false) const;
  // "" when usable, else the first failing laser: "laser 2 missing: no blob within 30 px of its
  // epipolar segment".
  std::string failure(bool accept_saturated = false) const;
};

class SpotDetector {
 public:
  // The controller's model: model camera and model sensor. Throws std::invalid_argument.
  SpotDetector(const PinholeCamera<double>& model_camera, const LaserSensor<double>& model_sensor,
               const DetectorOptions& options = {});

  // Not thread-safe (reuses buffers). `previous` enables tracking. Throws std::invalid_argument
  // for an image that is not CV_8UC1 of the camera's size.
  DetectionResult detect(const cv::Mat& image, const DetectionResult* previous = nullptr,
                         bool reacquire = true);

  const std::vector<EpipolarSegment>& segments() const { return segments_; }
  const DetectorOptions& options() const { return options_; }

 private:
  double estimate_noise(const cv::Mat& image) const;
  // Returns the threshold used (raised by the clutter).
  double find_blobs(const cv::Mat& image, double threshold, std::vector<Blob>& blobs);
  void refine(const cv::Mat& image, Blob& blob) const;
  void associate(const std::vector<Blob>& blobs, const DetectionResult* track,
                 DetectionResult& out) const;

  PinholeCamera<double> camera_;
  LaserSensor<double> sensor_;
  DetectorOptions options_;
  std::vector<EpipolarSegment> segments_;
  // Buffers.
  std::vector<double> tile_mean_, tile_bg_;
  std::vector<unsigned char> tile_max_, tile_flag_;
  cv::Mat binary_, labels_, stats_, centroids_, opened_, kernel_;
};

// Draws the segments, the detections (circle + status) and optionally the ground truth (small
// crosses) on a BGR copy of a CV_8UC1 frame, upscaled by `scale` (1..8).
cv::Mat draw_detections(const cv::Mat& image, const std::vector<EpipolarSegment>& segments,
                        const DetectionResult& detection,
                        const std::vector<Eigen::Vector2d>* truth = nullptr, int scale = 2);

}  // namespace slvs::inline vision
