#include <slvs/parallel/param_range.hpp>

#include <charconv>
#include <cmath>
#include <random>

#include <slvs/parallel/analysis_error.hpp>

namespace slvs::inline parallel {
namespace {

bool parse_double(std::string_view text, double& value) {
  if (text.empty()) return false;
  // from_chars does not take a leading '+'.
  if (text.front() == '+') text.remove_prefix(1);
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  return ec == std::errc() && end == text.data() + text.size();
}

std::string trimmed(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return std::string(s);
}

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

}  // namespace

ParamRange parse_param_range(std::string_view text, std::string_view option, bool count_required) {
  const std::string context = std::string(option) + " '" + std::string(text) + "'";
  const auto eq = text.find('=');
  if (eq == std::string_view::npos)
    throw AnalysisError(context + ": expected KEY=LO:HI" + (count_required ? ":N" : "[:N]"));
  ParamRange r;
  r.key = trimmed(text.substr(0, eq));
  if (r.key.empty()) throw AnalysisError(context + ": empty key");
  const std::string_view spec = text.substr(eq + 1);
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (;;) {
    const auto colon = spec.find(':', start);
    parts.push_back(trimmed(spec.substr(
        start, colon == std::string_view::npos ? std::string_view::npos : colon - start)));
    if (colon == std::string_view::npos) break;
    start = colon + 1;
  }
  if (parts.size() != 3 && parts.size() != 2)
    throw AnalysisError(context + ": expected KEY=LO:HI" + (count_required ? ":N" : "[:N]"));
  if (parts.size() == 2 && count_required)
    throw AnalysisError(context + ": missing the number of values (KEY=LO:HI:N; or use --samples)");
  if (!parse_double(parts[0], r.lo) || !std::isfinite(r.lo))
    throw AnalysisError(context + ": LO is not a finite number: '" + parts[0] + "'");
  if (!parse_double(parts[1], r.hi) || !std::isfinite(r.hi))
    throw AnalysisError(context + ": HI is not a finite number: '" + parts[1] + "'");
  if (r.lo > r.hi) throw AnalysisError(context + ": LO > HI");
  if (parts.size() == 3) {
    long n = 0;
    const auto [end, ec] = std::from_chars(parts[2].data(), parts[2].data() + parts[2].size(), n);
    if (ec != std::errc() || end != parts[2].data() + parts[2].size())
      throw AnalysisError(context + ": N is not an integer: '" + parts[2] + "'");
    if (n < 1) throw AnalysisError(context + ": N must be >= 1, got " + parts[2]);
    if (n > 100000000) throw AnalysisError(context + ": N is too large");
    r.count = int(n);
  }
  return r;
}

double grid_value(const ParamRange& r, int k) {
  if (k <= 0 || r.count <= 1) return r.lo;
  if (k >= r.count - 1) return r.hi;
  return r.lo + (r.hi - r.lo) * (double(k) / double(r.count - 1));
}

std::size_t grid_size(std::span<const int> counts) {
  std::size_t n = 1;
  for (const int c : counts) {
    if (c < 1) throw AnalysisError("grid: an axis has no value");
    n *= std::size_t(c);
    if (n > (std::size_t(1) << 40)) throw AnalysisError("grid: too many points");
  }
  return n;
}

std::vector<int> grid_indices(std::span<const int> counts, std::size_t index) {
  std::vector<int> k(counts.size());
  for (std::size_t a = counts.size(); a-- > 0;) {
    k[a] = int(index % std::size_t(counts[a]));
    index /= std::size_t(counts[a]);
  }
  return k;
}

std::vector<double> monte_carlo_values(std::span<const ParamRange> boxes, std::uint64_t seed,
                                       std::size_t index) {
  std::mt19937_64 rng(splitmix64(splitmix64(seed) ^ splitmix64(0x5eed0000ULL + index)));
  std::vector<double> v;
  v.reserve(boxes.size());
  for (const ParamRange& b : boxes) {
    // 53 random bits -> [0, 1), independent of the standard library's distributions.
    const double u = double(rng() >> 11) * 0x1.0p-53;
    v.push_back(b.lo == b.hi ? b.lo : b.lo + (b.hi - b.lo) * u);
  }
  return v;
}

}  // namespace slvs::inline parallel
