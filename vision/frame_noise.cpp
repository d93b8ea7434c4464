// Camera noise and quantisation (frame_noise.hpp).
#include <slvs/vision/frame_noise.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

namespace slvs::inline vision {
namespace {

// SplitMix64 finaliser: decorrelates (seed, frame) pairs.
std::uint64_t mix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// Standard normal deviates by Marsaglia and Tsang's ziggurat (256 layers, 52-bit mantissas, as
// in numpy's generator): exact, deterministic across standard libraries (std::normal_distribution
// is implementation-defined) and several times faster.
class Ziggurat {
 public:
  Ziggurat() {
    const double m1 = 4503599627370496.0;  // 2^52
    double dn = kR, tn = dn;
    const double vn = 4.92867323399e-3;
    const double q = vn / std::exp(-0.5 * dn * dn);
    k_[0] = std::uint64_t((dn / q) * m1);
    k_[1] = 0;
    w_[0] = q / m1;
    w_[255] = dn / m1;
    f_[0] = 1.0;
    f_[255] = std::exp(-0.5 * dn * dn);
    for (int i = 254; i >= 1; --i) {
      dn = std::sqrt(-2.0 * std::log(vn / dn + std::exp(-0.5 * dn * dn)));
      k_[i + 1] = std::uint64_t((dn / tn) * m1);
      tn = dn;
      f_[i] = std::exp(-0.5 * dn * dn);
      w_[i] = dn / m1;
    }
  }

  double operator()(std::mt19937_64& rng) const {
    for (;;) {
      std::uint64_t r = rng();
      const int idx = int(r & 0xff);
      r >>= 8;
      const bool negative = r & 1;
      const std::uint64_t rabs = (r >> 1) & 0x000fffffffffffffull;
      double x = double(rabs) * w_[idx];
      if (negative) x = -x;
      if (rabs < k_[idx]) return x;
      if (idx == 0) {  // the tail beyond R
        for (;;) {
          const double xx = -std::log1p(-uniform(rng)) / kR;
          const double yy = -std::log1p(-uniform(rng));
          if (yy + yy > xx * xx) return negative ? -(kR + xx) : kR + xx;
        }
      }
      if ((f_[idx - 1] - f_[idx]) * uniform(rng) + f_[idx] < std::exp(-0.5 * x * x)) return x;
    }
  }

 private:
  static constexpr double kR = 3.6541528853610087963519472518;
  static double uniform(std::mt19937_64& rng) { return double(rng() >> 11) * 0x1.0p-53; }
  std::uint64_t k_[256];
  double w_[256], f_[256];
};

const Ziggurat& ziggurat() {
  static const Ziggurat z;
  return z;
}

}  // namespace

cv::Mat expose_with_noise(const cv::Mat& value, double scale, double read_noise,
                          double electrons_per_grey, std::uint64_t seed,
                          std::uint64_t frame_index) {
  if (value.type() != CV_32FC1 && value.type() != CV_32FC3)
    throw std::invalid_argument("expose_with_noise: the value must be CV_32FC1 or CV_32FC3");
  std::mt19937_64 rng(mix(seed ^ mix(frame_index + 0x5851F42D4C957F2Dull)));
  const Ziggurat& normal = ziggurat();
  const double read2 = read_noise * read_noise;
  const double shot = electrons_per_grey > 0.0 ? 1.0 / electrons_per_grey : 0.0;
  const bool noisy = read2 > 0.0 || shot > 0.0;
  const int channels = value.channels();
  cv::Mat frame(value.rows, value.cols, channels == 3 ? CV_8UC3 : CV_8UC1);
  for (int j = 0; j < value.rows; ++j) {
    const float* in = value.ptr<float>(j);
    unsigned char* out = frame.ptr<unsigned char>(j);
    for (int i = 0; i < value.cols * channels; ++i) {
      double g = scale * in[i];
      if (noisy) g += std::sqrt(read2 + shot * std::max(g, 0.0)) * normal(rng);
      out[i] = static_cast<unsigned char>(std::clamp(g, 0.0, 255.0) + 0.5);  // rounds
    }
  }
  return frame;
}

}  // namespace slvs::inline vision
