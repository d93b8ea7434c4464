// Direct codes: each projector column has its own grey level (grey_ramp) or hue (rainbow). Dense,
// codes columns; the resolution is that of the 8-bit levels (code_width_u: the projector columns
// per level, at least 1), and noise, ambient light and the surface colour enter the code directly.
//
// Response model (known by calibration): captured = albedo x 255 (value / 255)^gamma + ambient,
// value the pattern's 8-bit level, gamma = one_shot.gamma.
//
// grey_ramp (Carrihill & Hummel's intensity ratio). Frames: the wedge, value(j) =
// round(255 (j + 1/2) / width) at column j; the flat (white) frame, 255; and with
// grey_ramp_black_frame a black frame (0) measuring the ambient light (else ambient is taken as
// 0). Decoding per pixel: ratio = (I_wedge - I_black) / (I_flat - I_black) cancels the albedo;
// u_p = width ratio^(1/gamma). Refused where I_flat - I_black < min_signal or the ratio is
// outside [-0.05, 1.05] (clamped to [0, 1] inside). Confidence: (I_flat - I_black) / 255.
// Two or three frames: not one-shot. Colour frames are converted to grey.
//
// rainbow (Tajima & Iwakawa). One colour frame: the fully saturated hue H(j) = 240 (j + 1/2) /
// width degrees (red, yellow, green, cyan, blue: the ramp stops short of the wrap from magenta
// back to red). Decoding: each channel linearised, c = (I_c / 255)^(1/gamma), the hue computed
// from (r, g, b) (the HSV hexcone formula), u_p = width H / 240. Refused where the largest
// channel is below min_signal, the saturation (max - min) / max is below 0.5 (grey: no hue), or
// the hue is outside [-6, 246] degrees. Confidence: saturation x min(1, largest / 128).
// A coloured surface scales the channels and so shifts the hue: a wrong column, not a refusal.
// With rainbow_white_reference a second, white frame is projected and each channel is divided
// by it before linearising (c = (I_c / W_c)^(1/gamma)), which cancels a per-channel albedo (T.
// Sato's idea of cancelling the object colour); the price is a second frame (no longer one-shot,
// motion between the frames breaks it) and the noise of the division where W_c is small.
// Neither corrects the channel crosstalk of the camera.
#pragma once

#include <memory>

#include <slvs/coded/pattern.hpp>

namespace slvs::inline coded {

std::unique_ptr<Pattern> make_direct_code_pattern(PatternKind kind, const PatternOptions& options);

}  // namespace slvs::inline coded
