// The one-shot family: option checks and dispatch (one_shot.hpp).
#include <slvs/coded/one_shot.hpp>

#include <cmath>
#include <sstream>
#include <stdexcept>

#include <slvs/coded/direct_code.hpp>
#include <slvs/coded/marray_pattern.hpp>
#include <slvs/coded/stripe_patterns.hpp>

namespace slvs::inline coded {
namespace {

template <class T>
void require(bool ok, const char* field, const char* rule, T value) {
  if (ok) return;
  std::ostringstream message;
  message << "one_shot." << field << ": must be " << rule << ", got " << value;
  throw std::invalid_argument(message.str());
}

long long power(int base, int exponent) {
  long long p = 1;
  for (int i = 0; i < exponent && p <= (1LL << 40); ++i) p *= base;
  return p;
}

// The stripe width, and the sequence length (symbols^order) against the order's field.
void check_stripes(const PatternOptions& options, int symbols, int order, const char* order_field) {
  const OneShotOptions& o = options.one_shot;
  require(o.stripe_width == 0 || o.stripe_width >= 2, "stripe_width", ">= 2 (or 0: automatic)",
          o.stripe_width);
  require(o.stripe_width <= options.width / 2, "stripe_width", "at most half the projector width",
          o.stripe_width);
  require(power(symbols, order) <= 4096, order_field,
          "such that the sequence has <= 4096 transitions", order);
}

}  // namespace

std::unique_ptr<Pattern> make_one_shot_pattern(PatternKind kind, const PatternOptions& options) {
  const OneShotOptions& o = options.one_shot;
  require(o.min_signal >= 1 && o.min_signal <= 254, "min_signal", "in [1, 254]", o.min_signal);
  switch (kind) {
    case PatternKind::kDebruijnStripes:
      require(o.debruijn_symbols >= 2 && o.debruijn_symbols <= 5, "debruijn_symbols", "in 2..5",
              o.debruijn_symbols);
      require(o.debruijn_order >= 2 && o.debruijn_order <= 6, "debruijn_order", "in 2..6",
              o.debruijn_order);
      check_stripes(options, o.debruijn_symbols, o.debruijn_order, "debruijn_order");
      return make_stripe_pattern(kind, options);
    case PatternKind::kPagesDebruijn:
      require(o.pages_hues >= 3 && o.pages_hues <= 6, "pages_hues", "in 3..6", o.pages_hues);
      require(o.pages_order >= 2 && o.pages_order <= 8, "pages_order", "in 2..8", o.pages_order);
      require(o.pages_border_level >= 0.2 && o.pages_border_level <= 0.8, "pages_border_level",
              "in [0.2, 0.8]", o.pages_border_level);
      require(o.stripe_width == 0 || o.stripe_width >= 4, "stripe_width",
              ">= 4 for pages_debruijn (a peak inside each stripe)", o.stripe_width);
      check_stripes(options, o.pages_hues - 1, o.pages_order, "pages_order");
      return make_stripe_pattern(kind, options);
    case PatternKind::kMarray:
      require(o.marray_spacing >= 6, "marray_spacing", ">= 6", o.marray_spacing);
      require(o.marray_colours >= 2 && o.marray_colours <= 6, "marray_colours", "in 2..6",
              o.marray_colours);
      require(o.marray_window >= 2 && o.marray_window <= 3, "marray_window", "2 or 3",
              o.marray_window);
      require(o.marray_min_distance >= 1 && o.marray_min_distance <= 2, "marray_min_distance",
              "1 or 2", o.marray_min_distance);
      require(o.marray_spot_radius == 0 ||
                  (o.marray_spot_radius >= 1 && o.marray_spot_radius <= 0.45 * o.marray_spacing),
              "marray_spot_radius", "0 (automatic) or in [1, 0.45 marray_spacing]",
              o.marray_spot_radius);
      require(options.width / o.marray_spacing >= o.marray_window &&
                  options.height / o.marray_spacing >= o.marray_window,
              "marray_spacing", "small enough for one window of spots on the projector",
              o.marray_spacing);
      return make_marray_pattern(options);
    case PatternKind::kGreyRamp:
    case PatternKind::kRainbow:
      require(std::isfinite(o.gamma) && o.gamma > 0.2 && o.gamma <= 5, "gamma", "in (0.2, 5]",
              o.gamma);
      return make_direct_code_pattern(kind, options);
    default:
      break;
  }
  throw std::invalid_argument(std::string("pattern ") + to_string(kind) + ": not a one-shot kind");
}

}  // namespace slvs::inline coded
