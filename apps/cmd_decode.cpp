// slvs decode: decodes frames of a real camera with a coded structured-light pattern and
// triangulates them with the scenario's camera and projector (docs/coded_light.md, docs/cli.md).
//
//   slvs decode --pattern NAME --frames DIR [--scenario FILE] [--set KEY=VALUE ...] [--out DIR]
//
// DIR holds the captured frames as 000.png, 001.png, ... in projection order (what slvs scan
// writes in frames/), exactly as many as the pattern projects, each the scenario camera's size,
// 8-bit grey or colour. Without --scenario, the embedded default scenario (its camera and
// projector) is used. The output directory (default results/decode-<pattern>) receives
// correspondences.csv, points.ply, decoded.png, summary.json and scenario.toml, without the
// ground-truth columns.
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <iostream>
#include <stdexcept>

#include <slvs/coded/scan.hpp>
#include <slvs/scenario/scenario_toml.hpp>

#include "command_options.hpp"
#include "command_registry.hpp"
#include "scan_output.hpp"

namespace slvs::cli {
namespace {

namespace fs = std::filesystem;

struct DecodeCliOptions {
  std::string scenario_file;
  std::vector<std::string> overrides;
  std::string frames_dir;
  OutputOption out;
  PatternKind pattern = PatternKind::kGray;
};

// NNN.png: digits, then ".png".
bool is_frame_name(const std::string& name, long* index) {
  if (name.size() < 5 || name.substr(name.size() - 4) != ".png") return false;
  const std::string digits = name.substr(0, name.size() - 4);
  if (digits.empty() || digits.size() > 6) return false;
  for (const char c : digits)
    if (!std::isdigit(static_cast<unsigned char>(c))) return false;
  *index = std::stol(digits);
  return true;
}

// The frames 000.png ... (count - 1).png of `dir`, in order. Throws std::invalid_argument.
std::vector<cv::Mat> read_frames(const std::string& dir, int count, const std::string& pattern) {
  if (!fs::is_directory(dir))
    throw std::invalid_argument("--frames: " + dir + " is not a directory");
  std::vector<std::pair<long, fs::path>> found;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    long index = 0;
    if (e.is_regular_file() && is_frame_name(e.path().filename().string(), &index))
      found.emplace_back(index, e.path());
  }
  std::sort(found.begin(), found.end());
  if (static_cast<int>(found.size()) != count)
    throw std::invalid_argument("--frames: pattern " + pattern + " needs " + std::to_string(count) +
                                " frames (000.png ...), found " + std::to_string(found.size()) +
                                " in " + dir);
  std::vector<cv::Mat> frames;
  for (int i = 0; i < count; ++i) {
    if (found[std::size_t(i)].first != i)
      throw std::invalid_argument("--frames: frame " + std::to_string(i) + " is missing in " + dir +
                                  " (found " + found[std::size_t(i)].second.filename().string() +
                                  ")");
    const std::string path = found[std::size_t(i)].second.string();
    cv::Mat image = cv::imread(path, cv::IMREAD_UNCHANGED);
    if (image.empty()) throw std::invalid_argument("--frames: cannot read " + path);
    if (image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3))
      throw std::invalid_argument("--frames: " + path + " is not an 8-bit grey or colour image");
    frames.push_back(image);
  }
  return frames;
}

int run_decode(const DecodeCliOptions& o) {
  Scenario scenario = o.scenario_file.empty()
                          ? parse_scenario(default_scenario_toml(), o.overrides, "default.toml")
                          : load_scenario_file(o.scenario_file, o.overrides);
  scenario.scan.pattern = o.pattern;
  const ScanSystem system = build_scan_system(scenario);
  const std::string out = o.out.or_default("results/decode-" + std::string(to_string(o.pattern)));
  CommandOutputs::probe(out, "decode");
  const int count = system.code->traits().frames;
  std::vector<cv::Mat> frames = read_frames(o.frames_dir, count, to_string(o.pattern));
  const ScanResult result = decode_frames(system, std::move(frames));
  CommandOutputs outputs(out, "decode");
  write_scan_results(outputs, system, result);
  outputs.commit();
  std::cout << scan_summary_line(result) << "\n  outputs: " << outputs.listing() << std::endl;
  return 0;
}

const Command<DecodeCliOptions> kDecode(
    "decode",
    "Decode captured frames (000.png, 001.png, ...) of a coded structured-light pattern and "
    "triangulate them with the scenario's camera and projector",
    [](CLI::App* sub, DecodeCliOptions* o) {
      add_enum_option(*sub, "--pattern", o->pattern, "Pattern the frames show")->required();
      sub->add_option("--frames", o->frames_dir, "Directory of the frames 000.png, 001.png, ...")
          ->type_name("DIR")
          ->required();
      sub->add_option("--scenario", o->scenario_file,
                      "Scenario giving the camera, projector and [scan] options (default: the "
                      "embedded default scenario)")
          ->type_name("FILE");
      add_set_option(*sub, o->overrides);
      add_out_option(*sub, o->out, "results/decode-<pattern>");
    },
    [](DecodeCliOptions* o) { return run_decode(*o); });

}  // namespace
}  // namespace slvs::cli
