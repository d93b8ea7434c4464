// SpotDetector::associate (detect.hpp): blobs to lasers along the epipolar segments, with the
// previous frame's track when there is one; ambiguous and missing spots are reported.
#include <slvs/vision/detect.hpp>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace slvs::inline vision {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string px_text(const Eigen::Vector2d& p) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "(%.1f, %.1f)", p.x(), p.y());
  return buf;
}

std::string num_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

}  // namespace

void SpotDetector::associate(const std::vector<Blob>& blobs, const DetectionResult* track,
                             DetectionResult& out) const {
  const int K = int(sensor_.size()), J = int(blobs.size());
  const DetectorOptions& o = options_;
  out.lasers.assign(K, LaserDetection{});
  out.rejected.clear();
  std::vector<std::vector<int>> cand(K);
  std::vector<double> dist(std::size_t(K) * J, kInf);
  std::vector<char> eligible(J, 0);
  for (int j = 0; j < J; ++j) {
    const Blob& b = blobs[j];
    int nearest = -1;
    double dn = kInf;
    for (int k = 0; k < K; ++k) {
      const double d = segments_[k].distance(b.centroid);
      dist[std::size_t(k) * J + j] = d;
      if (d < dn) dn = d, nearest = k;
    }
    if (b.area < o.min_area || b.area > o.max_area) {
      out.rejected.push_back(
          {b, b.area < o.min_area ? BlobRejection::kTooSmall : BlobRejection::kTooLarge, nearest,
           dn});
      continue;
    }
    bool in_gate = false, in_track = track == nullptr;
    for (int k = 0; k < K; ++k) {
      if (dist[std::size_t(k) * J + j] > o.gate) continue;
      in_gate = true;
      if (track && (b.centroid - *track->lasers[k].pixel).norm() > o.track_radius) continue;
      in_track = true;
      cand[k].push_back(j);
    }
    if (!in_gate)
      out.rejected.push_back({b, BlobRejection::kOffEpipolar, nearest, dn});
    else if (!in_track)
      out.rejected.push_back({b, BlobRejection::kOutsideTrack, nearest, dn});
    else
      eligible[j] = 1;
  }

  // Maximum matchings (at most one blob per laser, one laser per blob), by enumeration.
  double combos = 1.0;
  for (int k = 0; k < K; ++k) combos *= double(cand[k].size() + 1);
  std::vector<int> best(K, -1);
  std::vector<char> ambiguous(K, 0);
  if (combos > 2e5) {  // pathological: everything with more than one option is ambiguous
    for (int k = 0; k < K; ++k) {
      if (cand[k].size() == 1) best[k] = cand[k][0];
      if (cand[k].size() > 1) ambiguous[k] = 1;
    }
  } else {
    std::vector<int> cur(K, -1);
    std::vector<char> used(J, 0);
    int best_count = -1;
    double best_cost = kInf;
    // Pass 0 finds the best matching, pass 1 marks lasers that an admissible alternative changes.
    for (int pass = 0; pass < 2; ++pass) {
      auto visit = [&](auto&& self, int k, int count, double cost) -> void {
        if (k == K) {
          if (pass == 0) {
            if (count > best_count || (count == best_count && cost < best_cost))
              best_count = count, best_cost = cost, best = cur;
          } else if (count == best_count && cost <= best_cost + o.ambiguity_margin) {
            for (int q = 0; q < K; ++q)
              if (cur[q] != best[q]) ambiguous[q] = 1;
          }
          return;
        }
        for (int j : cand[k]) {
          if (used[j]) continue;
          used[j] = 1, cur[k] = j;
          self(self, k + 1, count + 1, cost + dist[std::size_t(k) * J + j]);
          used[j] = 0, cur[k] = -1;
        }
        self(self, k + 1, count, cost);
      };
      visit(visit, 0, 0, 0.0);
    }
  }

  std::vector<char> assigned(J, 0);
  for (int k = 0; k < K; ++k) {
    LaserDetection& d = out.lasers[k];
    d.candidates = int(cand[k].size());
    d.epipolar_distance = kNaN;
    if (ambiguous[k]) {
      d.status = DetectionStatus::kAmbiguous;
      d.detail = std::to_string(cand[k].size()) + " blob" + (cand[k].size() == 1 ? "" : "s") +
                 " within " + num_text(o.gate) + " px of its epipolar segment";
      for (std::size_t i = 0; i < cand[k].size(); ++i) {
        const int j = cand[k][i];
        d.detail += std::string(i == 0 ? ": " : ", ") + px_text(blobs[j].centroid) + " at " +
                    num_text(dist[std::size_t(k) * J + j]) + " px";
      }
      if (cand[k].size() == 1) d.detail += ", also a candidate of another laser";
      continue;
    }
    if (best[k] < 0) {
      d.status = DetectionStatus::kMissing;
      d.detail = cand[k].empty()
                     ? "no blob within " + num_text(o.gate) + " px of its epipolar segment"
                     : "its only candidate belongs to another laser";
      continue;
    }
    const Blob& b = blobs[best[k]];
    assigned[best[k]] = 1;
    d.blob = b;
    d.pixel = b.centroid;
    d.epipolar_distance = dist[std::size_t(k) * J + best[k]];
    if (b.touches_border) {
      d.status = DetectionStatus::kCutByBorder;
      d.detail = "blob at " + px_text(b.centroid) + " touches the image border";
    } else if (b.saturated_pixels > 0) {
      d.status = DetectionStatus::kSaturated;
      d.detail = std::to_string(b.saturated_pixels) + " saturated pixel" +
                 (b.saturated_pixels == 1 ? "" : "s") + " at " + px_text(b.centroid);
    } else {
      d.status = DetectionStatus::kOk;
    }
  }
  for (int j = 0; j < J; ++j) {
    if (!eligible[j] || assigned[j]) continue;
    int nearest = -1;
    double dn = kInf;
    bool of_ambiguous = false;
    for (int k = 0; k < K; ++k) {
      const double d = dist[std::size_t(k) * J + j];
      if (d < dn) dn = d, nearest = k;
      if (ambiguous[k] && std::find(cand[k].begin(), cand[k].end(), j) != cand[k].end())
        of_ambiguous = true;
    }
    out.rejected.push_back({blobs[j],
                            of_ambiguous ? BlobRejection::kAmbiguous : BlobRejection::kUnassigned,
                            nearest, dn});
  }
}

}  // namespace slvs::inline vision
