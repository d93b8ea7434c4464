// Coded structured-light patterns: generation (projector images) and decoding (camera frames to
// projector coordinates), one interface for every pattern of docs/coded_light.md.
//
// Coordinates. Projector pixel (i, j) covers [i, i + 1) x [j, j + 1) in projector coordinates
// (u_p, v_p), so its centre is (i + 0.5, j + 0.5); the same convention as PinholeCamera. A decoded
// map holds, at camera pixel (c, r) (centre (c + 0.5, r + 0.5)), the projector coordinates of the
// surface point seen at that camera pixel centre, in projector pixels, sub-pixel where the pattern
// gives it (phase, edges, peaks), else the centre of the decoded codeword's projector pixels.
//
// Images. Patterns are CV_8UC1 (grey) or CV_8UC3 (colour, OpenCV's BGR order) at the projector's
// resolution, in projection order. Frames given to decode() are the camera's captures in the same
// order, CV_8UC1 or CV_8UC3, all of one size (the camera's); a colour pattern needs colour frames.
// Identity capture: decoding the generated images themselves (a camera of the projector's size
// looking straight at the pattern) gives back every codeword exactly.
//
// Refusal. A decoder never guesses: a pixel whose code is ambiguous (a bit too close to its
// threshold, a window not found in the code, a colour too far from every symbol) is left undecoded
// (NaN) with confidence 0.
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include <slvs/scenario/scan_options.hpp>  // TimeCodeOptions, OneShotOptions
#include <slvs/scenario/scenario.hpp>      // PatternKind, CodedAxes (the [scan] vocabulary)

namespace slvs::inline coded {

// Every option of every pattern. The family blocks are in their own headers.
struct PatternOptions {
  int width = 1024;  // projector columns, >= 2
  int height = 768;  // projector rows, >= 2
  // Time-multiplexed codes (binary, gray, nary_gray, gray_phase_shift, line_shift): which axes to
  // code. opencv_gray always codes both (as OpenCV does); one-shot patterns code what their
  // family block says.
  CodedAxes axes = CodedAxes::kColumns;
  TimeCodeOptions time;     // scenario/scan_options.hpp
  OneShotOptions one_shot;  // scenario/scan_options.hpp
};

// What a pattern is, for tables and for judging its decoded maps.
struct PatternTraits {
  CodedAxes axes = CodedAxes::kColumns;
  bool colour = false;    // needs a colour camera
  bool one_shot = false;  // a single frame: suits moving objects
  int frames = 0;         // images projected
  // Width in projector pixels of one codeword along each coded axis (1 for a full-resolution Gray
  // code, the stripe width for stripes, the spot spacing for an M-array): a decoded coordinate
  // farther than this from the truth is a wrong code.
  double code_width_u = 1.0;
  double code_width_v = 1.0;
  // Dense: every lit pixel gets a code (time multiplexing, direct codes); sparse: only the pixels
  // of located features (edges, peaks, spots).
  bool dense = true;
};

// A decoded map, at camera resolution.
struct DecodedMap {
  cv::Mat u;           // CV_64F: projector u_p at the pixel centre; NaN where not decoded
  cv::Mat v;           // CV_64F: projector v_p; NaN where not decoded or rows not coded
  cv::Mat confidence;  // CV_64F in [0, 1]; 0 where not decoded
};

class Pattern {
 public:
  virtual ~Pattern() = default;
  virtual PatternKind kind() const = 0;
  virtual PatternTraits traits() const = 0;
  // The projector images, in projection order (traits().frames of them).
  virtual std::vector<cv::Mat> generate() const = 0;
  // Decodes captured frames (same count and order as generate()). Throws std::invalid_argument
  // on a wrong frame count, mixed sizes or types, or grey frames for a colour pattern.
  virtual DecodedMap decode(const std::vector<cv::Mat>& frames) const = 0;
};

// Checks the options (throws std::invalid_argument naming the field) and builds the pattern.
std::unique_ptr<Pattern> make_pattern(PatternKind kind, const PatternOptions& options);

// Every pattern kind, in declaration order.
std::vector<PatternKind> all_pattern_kinds();

// An empty map (NaN, confidence 0) of the given camera size.
DecodedMap empty_decoded_map(cv::Size camera_size);

// Checks frames for decode(): `expected` frames, one size, one type (CV_8UC1 or CV_8UC3), colour
// when `colour`. Throws std::invalid_argument("<pattern>: ...").
void check_frames(const std::vector<cv::Mat>& frames, int expected, bool colour,
                  const std::string& pattern);

}  // namespace slvs::inline coded
