// slvs render: one synthetic frame of a scenario at its initial (or desired) pose (docs/images.md).
//
//   slvs render --scenario FILE --out FRAME.png [--set KEY=VALUE ...] [--pose initial|desired]
//               [--seed N] [--noise SIGMA] [--beam-radius M] [--supersampling N] [--gate PX]
//               [--annotate]
//
// Writes the PNG atomically (a temporary file renamed onto FRAME.png), prints the ground truth of
// every spot and, with --annotate, the detections drawn over the frame instead of the raw frame.
// The PNG carries a tEXt chunk "Software: slvs render"; an existing FRAME.png is replaced only
// when it carries it (slvs wrote it), checked before rendering and again before writing.

#include <boost/crc.hpp>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <slvs/io/output_files.hpp>
#include <slvs/scenario/scenario_toml.hpp>
#include <slvs/vision/detect.hpp>
#include <slvs/vision/render.hpp>

#include "command_options.hpp"
#include "command_registry.hpp"

namespace slvs::cli {
namespace {

// ---- The PNG's ownership tag. ----

constexpr std::string_view kPngSignature("\x89PNG\r\n\x1a\n", 8);
constexpr std::string_view kSoftwareKeyword("Software\0", 9);
constexpr std::string_view kSoftwareTag = "slvs render";

void append_be32(std::string& out, std::uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) out += char((v >> shift) & 0xff);
}

std::uint32_t read_be32(std::string_view bytes, std::size_t at) {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < 4; ++i) v = (v << 8) | std::uint8_t(bytes[at + i]);
  return v;
}

// `png` (as encode_png writes it: signature, then IHDR) with a tEXt chunk "Software" =
// "slvs render" after IHDR. The chunk CRC is CRC-32 over type and data (PNG spec, section 5.3).
std::string tagged_png(const std::string& png) {
  const std::size_t ihdr_end = 8 + 12 + 13;
  if (png.size() < ihdr_end || png.compare(0, 8, kPngSignature) != 0 || read_be32(png, 8) != 13 ||
      png.compare(12, 4, "IHDR") != 0)
    throw OutputError("render: unexpected PNG encoding");
  std::string chunk = "tEXt";
  chunk += kSoftwareKeyword;
  chunk += kSoftwareTag;
  boost::crc_32_type crc;
  crc.process_bytes(chunk.data(), chunk.size());
  std::string out = png.substr(0, ihdr_end);
  append_be32(out, std::uint32_t(chunk.size() - 4));
  out += chunk;
  append_be32(out, crc.checksum());
  out += png.substr(ihdr_end);
  return out;
}

// True when `bytes` is a PNG whose chunks before IDAT include the tag of tagged_png.
bool has_render_tag(std::string_view bytes) {
  if (bytes.substr(0, 8) != kPngSignature) return false;
  for (std::size_t at = 8; at + 12 <= bytes.size();) {
    const std::size_t length = read_be32(bytes, at);
    const std::string_view type = bytes.substr(at + 4, 4);
    if (type == "IDAT" || length > bytes.size() - at - 12) return false;
    const std::string_view data = bytes.substr(at + 8, length);
    if (type == "tEXt" && data.substr(0, kSoftwareKeyword.size()) == kSoftwareKeyword &&
        data.substr(kSoftwareKeyword.size()) == kSoftwareTag)
      return true;
    at += 12 + length;
  }
  return false;
}

// Why `path` may not be (re)written by render, or "".
std::string render_output_refusal(const std::filesystem::path& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path parent = fs::absolute(path).parent_path();
  if (!fs::is_directory(fs::status(parent, ec))) return "its directory does not exist";
  const fs::file_status status = fs::symlink_status(path, ec);
  if (!fs::exists(status)) return "";
  if (fs::is_symlink(status)) return "is a symbolic link; slvs replaces only a file it wrote";
  if (!fs::is_regular_file(status)) return "exists and is not a regular file";
  if (has_render_tag(read_text_file(path))) return "";
  return "exists and is not a frame written by slvs render; slvs does not overwrite what it did "
         "not write: move it away or choose another --out";
}

void check_render_output(const std::string& path) {
  if (const std::string refusal = render_output_refusal(path); !refusal.empty())
    throw OutputError("--out '" + path + "': " + refusal);
}

struct RenderCliOptions {
  ScenarioInput input;
  std::string out;
  std::string pose = "initial";
  RenderOptions render;      // --seed, --noise, --beam-radius, --supersampling
  DetectorOptions detector;  // --gate
  bool annotate = false;
};

int run_render(const RenderCliOptions& o) {
  const Scenario scenario = o.input.load();
  const ServoSystem sys = build_servo_system(scenario);
  if (sys.object_task)
    throw ServoError("task.features: render needs laser features (object_points has no spots)");
  check_render_output(o.out);
  const Pose<double> pose =
      o.pose == "desired" ? sys.desired_pose
                          : pose_from_position_rotation_deg<double>(
                                scenario.task.initial_position, scenario.task.initial_rotation_deg);
  const RenderedFrame frame = render_frame(sys, pose, o.render);
  cv::Mat image = frame.image;
  std::string detection_text;
  if (o.annotate) {
    SpotDetector detector(sys.model_camera, sys.model_sensor, o.detector);
    const DetectionResult d = detector.detect(frame.image);
    std::vector<Eigen::Vector2d> truth;
    for (const auto& t : frame.truth)
      if (t.drawn) truth.push_back(t.pixel);
    image = draw_detections(frame.image, detector.segments(), d, &truth, 1);
    const std::string failure = d.failure();
    detection_text = failure.empty() ? "every spot detected" : failure;
  }
  const std::string png = tagged_png(encode_png(image, "render"));
  check_render_output(o.out);  // again: it may have appeared while rendering
  write_file_atomic(o.out, png);

  std::printf("scenario '%s': %s pose, %dx%d, seed %llu\n", scenario.name.c_str(), o.pose.c_str(),
              image.cols, image.rows, static_cast<unsigned long long>(o.render.seed));
  for (std::size_t k = 0; k < frame.truth.size(); ++k) {
    const SpotTruth& t = frame.truth[k];
    std::printf("  spot %zu: %-14s (%.3f, %.3f) px, peak %.0f over %.0f grey, incidence %.1f deg\n",
                k + 1, t.occluded ? "occluded" : to_string(t.status), t.pixel.x(), t.pixel.y(),
                t.peak, t.background, t.incidence_deg);
  }
  if (o.annotate) std::printf("  detection: %s\n", detection_text.c_str());
  std::printf("  wrote %s\n", o.out.c_str());
  return 0;
}

const Command<RenderCliOptions> kRender(
    "render", "Render one camera frame of the laser spots (PNG) at the scenario's initial pose",
    [](CLI::App* sub, RenderCliOptions* o) {
      add_scenario_input(*sub, o->input);
      sub->add_option("--out", o->out, "Output PNG (replaced on success)")
          ->type_name("FILE")
          ->required();
      sub->add_option("--pose", o->pose, "Camera pose")
          ->check(CLI::IsMember({"initial", "desired"}))
          ->capture_default_str();
      add_image_options(*sub, o->render, o->detector);
      sub->add_flag("--annotate", o->annotate,
                    "Run the detector and draw its result (segments, detections, truth)");
    },
    [](RenderCliOptions* o) { return run_render(*o); });

}  // namespace
}  // namespace slvs::cli
