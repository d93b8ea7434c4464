// Camera noise and quantisation, shared by the renderers of laser spots (vision/render.hpp) and
// of projected patterns (coded/pattern_render.hpp).
//
// Per pixel and channel, in row-major order: g = scale * value, plus Gaussian noise of variance
// read_noise^2 + max(g, 0) / electrons_per_grey (read and shot noise, the Gaussian approximation
// of Poisson; no shot noise when electrons_per_grey = 0), rounded and clamped to 0..255.
// Deterministic: the deviates of frame f of seed s come from std::mt19937_64 seeded with a hash
// (SplitMix64) of (s, f), turned into standard normals by Marsaglia and Tsang's ziggurat (the
// same numbers on every standard library; std::normal_distribution is implementation-defined).
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>

namespace slvs::inline vision {

// value: CV_32FC1 or CV_32FC3 (grey levels before `scale`). Returns CV_8UC1 or CV_8UC3.
cv::Mat expose_with_noise(const cv::Mat& value, double scale, double read_noise,
                          double electrons_per_grey, std::uint64_t seed, std::uint64_t frame_index);

}  // namespace slvs::inline vision
