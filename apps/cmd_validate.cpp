// slvs validate: the closed loop on rendered images beside the analytic discrete loop
// (docs/images.md, docs/cli.md).
//
//   slvs validate --scenario FILE [--out DIR] [--set KEY=VALUE ...] [--frames K] [--seed N]
//                 [--noise SIGMA] [--beam-radius M] [--supersampling N] [--gate PX] [--no-tracking]
//
// Both loops run in discrete time at the scenario's period (simulation.mode is forced to
// "discrete"). DIR (default results/validate) receives, atomically: validate.csv (one row per
// image-loop frame), summary.json, scenario.toml, K annotated frames frame_<k>.png and, unless
// --no-plot, spot_error.png, trajectory_difference.png and error_norm.png (apps/validate_plot.py,
// matplotlib, like every other plot of slvs).
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <slvs/io/output_files.hpp>
#include <slvs/io/plot_script.hpp>
#include <slvs/scenario/scenario_toml.hpp>
#include <slvs/servo/trajectory_io.hpp>
#include <slvs/vision/image_loop.hpp>

#include "command_options.hpp"
#include "command_registry.hpp"
#include "json_output.hpp"
#include "plot.hpp"

namespace slvs::cli {

std::string_view validate_plot_script();  // apps/validate_plot.py, embedded at build time

namespace {

using json = nlohmann::ordered_json;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct ValidateCliOptions {
  ScenarioInput input;
  OutputOption out;
  int frames = 4;
  ImageLoopOptions loop;  // --seed, --noise, --beam-radius, --supersampling, --gate, --no-tracking
  bool no_plot = false;
};

std::string fixed(double v, int digits = 3) {
  if (!std::isfinite(v)) return "n/a";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

// ---- The runs. ----

// Pose of the analytic run at time t (its last pose after it stopped).
const SimulationSample& analytic_at(const SimulationResult& r, double t, double period) {
  const long i = std::lround(t / period);
  return r.samples[std::size_t(std::clamp<long>(i, 0, long(r.samples.size()) - 1))];
}

double position_mm(const Pose<double>& a, const Pose<double>& b) {
  return 1000.0 * (a.p - b.p).norm();
}
double rotation_deg(const Pose<double>& a, const Pose<double>& b) {
  return so3_log<double>(Eigen::Matrix3d(a.R.transpose() * b.R)).norm() / kDegToRad;
}

// A frame with the detections drawn and a zoom on each spot below it.
cv::Mat annotated_frame(const cv::Mat& image, const std::vector<EpipolarSegment>& segments,
                        const ImageLoopSample& s) {
  std::vector<Eigen::Vector2d> truth;
  for (const auto& t : s.truth)
    if (t.drawn) truth.push_back(t.pixel);
  const cv::Mat full = draw_detections(image, segments, s.detection, &truth, 1);
  const int zoom = 8, half = 9, tile = 2 * half * zoom;  // draw_detections: scale <= 8
  const int K = int(s.detection.lasers.size());
  cv::Mat out(full.rows + tile + 24, std::max(full.cols, K * (tile + 8)), CV_8UC3,
              cv::Scalar(255, 255, 255));
  full.copyTo(out(cv::Rect(0, 0, full.cols, full.rows)));
  for (int k = 0; k < K; ++k) {
    Eigen::Vector2d c;
    if (s.detection.lasers[k].pixel)
      c = *s.detection.lasers[k].pixel;
    else if (std::size_t(k) < s.truth.size() && s.truth[k].drawn)
      c = s.truth[k].pixel;
    else
      continue;
    const cv::Rect want(int(std::floor(c.x())) - half, int(std::floor(c.y())) - half, 2 * half,
                        2 * half);
    const cv::Rect have = want & cv::Rect(0, 0, image.cols, image.rows);
    if (have.area() <= 0) continue;
    cv::Mat crop(2 * half, 2 * half, CV_8UC1, cv::Scalar(0));
    image(have).copyTo(crop(cv::Rect(have.x - want.x, have.y - want.y, have.width, have.height)));
    // Shift the detection into the crop's frame and draw it zoomed.
    DetectionResult local;
    local.lasers.assign(s.detection.lasers.size(), LaserDetection{});
    local.lasers[k] = s.detection.lasers[k];
    if (local.lasers[k].pixel) *local.lasers[k].pixel -= Eigen::Vector2d(want.x, want.y);
    local.lasers[k].blob.reset();
    std::vector<Eigen::Vector2d> t;
    if (std::size_t(k) < s.truth.size() && s.truth[k].drawn)
      t.push_back(s.truth[k].pixel - Eigen::Vector2d(want.x, want.y));
    std::vector<EpipolarSegment> none(segments.size());
    const cv::Mat z = draw_detections(crop, none, local, &t, zoom);
    const int x = k * (tile + 8);
    z.copyTo(out(cv::Rect(x, full.rows + 20, tile, tile)));
    std::string label = "spot " + std::to_string(k + 1);
    if (std::size_t(k) < s.spot_error.size() && std::isfinite(s.spot_error[k]))
      label += ": " + fixed(s.spot_error[k], 3) + " px";
    cv::putText(out, label, cv::Point(x + 2, full.rows + 15), cv::FONT_HERSHEY_SIMPLEX, 0.42,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  return out;
}

int run_validate(const ValidateCliOptions& o) {
  if (o.frames < 0) throw std::invalid_argument("validate: --frames must be >= 0");
  Scenario scenario = o.input.load();
  scenario.simulation.mode = SimulationMode::kDiscrete;
  const ServoSystem sys = build_servo_system(scenario);
  if (sys.object_task)
    throw ServoError("task.features: validate needs laser features (object_points has no spots)");
  const std::string out = o.out.or_default("results/validate");
  CommandOutputs::probe(out, "validate");  // refuses a bad --out before the runs
  const double T = scenario.simulation.period;

  ImageLoopOptions lo = o.loop;
  validate_detector_options(lo.detector);
  validate_render_options(lo.render);

  // Frames to draw: K evenly spaced over the longest possible run, plus the last one.
  const long max_frames =
      std::min<long>(scenario.simulation.max_steps, std::lround(scenario.simulation.t_final / T)) +
      1;
  std::set<long> wanted;
  for (int i = 0; i < o.frames; ++i)
    wanted.insert(o.frames == 1 ? 0 : std::lround(double(i) * (max_frames - 1) / (o.frames - 1)));
  SpotDetector drawer(sys.model_camera, sys.model_sensor, lo.detector);
  std::vector<std::pair<long, cv::Mat>> drawn;
  cv::Mat last_image;
  ImageLoopSample last_sample;
  lo.on_frame = [&](const ImageLoopSample& s, const cv::Mat& image) {
    if (wanted.count(s.frame))
      drawn.emplace_back(s.frame, annotated_frame(image, drawer.segments(), s));
    if (o.frames > 0) last_image = image.clone(), last_sample = s;
  };

  const SimulationResult analytic = simulate(sys);
  const ImageLoopResult image = simulate_image_loop(sys, lo);
  if (o.frames > 0 && (drawn.empty() || drawn.back().first != last_sample.frame))
    drawn.emplace_back(last_sample.frame,
                       annotated_frame(last_image, drawer.segments(), last_sample));

  // validate.csv and the series.
  const std::size_t K = sys.model_sensor.size();
  std::ostringstream csv;
  csv << "frame,t,px,py,pz,rx,ry,rz,ref_px,ref_py,ref_pz,ref_rx,ref_ry,ref_rz,dpos_mm,drot_deg,"
         "e_norm,ref_e_norm,feature_error_norm";
  for (std::size_t k = 1; k <= K; ++k)
    csv << ",status" << k << ",u" << k << ",v" << k << ",true_u" << k << ",true_v" << k << ",err"
        << k;
  csv << "\n";
  double fe2 = 0.0, max_dpos = 0.0, max_drot = 0.0;
  long fe_n = 0;
  std::vector<double> all_errors;
  for (const ImageLoopSample& s : image.samples) {
    const SimulationSample& a = analytic_at(analytic, s.t, T);
    const double dp = position_mm(s.pose, a.pose), dr = rotation_deg(s.pose, a.pose);
    max_dpos = std::max(max_dpos, dp), max_drot = std::max(max_drot, dr);
    const double en = s.evaluation.valid ? s.evaluation.e.norm() : kNaN;
    const double ea = a.evaluation.valid ? a.evaluation.e.norm() : kNaN;
    double fe = kNaN;
    if (s.evaluation.valid && s.s_true.size() == s.evaluation.s.size()) {
      fe = (s.evaluation.s - s.s_true).norm();
      fe2 += fe * fe, ++fe_n;
    }
    const Eigen::Vector3d r = so3_log<double>(s.pose.R) / kDegToRad;
    const Eigen::Vector3d ra = so3_log<double>(a.pose.R) / kDegToRad;
    csv << s.frame << ',' << format_number(s.t);
    for (int i = 0; i < 3; ++i) csv << ',' << format_number(s.pose.p(i));
    for (int i = 0; i < 3; ++i) csv << ',' << format_number(r(i));
    for (int i = 0; i < 3; ++i) csv << ',' << format_number(a.pose.p(i));
    for (int i = 0; i < 3; ++i) csv << ',' << format_number(ra(i));
    csv << ',' << format_number(dp) << ',' << format_number(dr) << ',' << format_number(en) << ','
        << format_number(ea) << ',' << format_number(fe);
    for (std::size_t k = 0; k < K; ++k) {
      const LaserDetection& d = s.detection.lasers[k];
      csv << ',' << to_string(d.status);
      csv << ',' << (d.pixel ? format_number(d.pixel->x()) : "") << ','
          << (d.pixel ? format_number(d.pixel->y()) : "");
      const bool has_truth = k < s.truth.size() && s.truth[k].drawn;
      csv << ',' << (has_truth ? format_number(s.truth[k].pixel.x()) : "") << ','
          << (has_truth ? format_number(s.truth[k].pixel.y()) : "");
      const double err = k < s.spot_error.size() ? s.spot_error[k] : kNaN;
      csv << ',' << (std::isfinite(err) ? format_number(err) : "");
      if (d.status == DetectionStatus::kOk && std::isfinite(err)) all_errors.push_back(err);
    }
    csv << '\n';
  }
  std::sort(all_errors.begin(), all_errors.end());
  const double p95 = all_errors.empty()
                         ? kNaN
                         : all_errors[std::min(all_errors.size() - 1,
                                               std::size_t(0.95 * double(all_errors.size())))];

  const Pose<double>& final_image = image.samples.back().pose;
  const Pose<double>& final_ref = analytic.samples.back().pose;
  const double final_dpos = position_mm(final_image, final_ref);
  const double final_drot = rotation_deg(final_image, final_ref);

  auto run_json = [&](const SimulationSummary& s) {
    json j;
    j["converged"] = s.converged;
    j["reason"] = to_string(s.reason);
    j["detail"] = s.detail;
    j["t_final"] = json_number(s.t_final);
    j["periods"] = s.steps;
    j["final_error_norm"] = json_number(s.final_error_norm);
    j["final_position"] = s.final_position ? json_vector(*s.final_position) : json(nullptr);
    j["final_rotation_deg"] =
        s.final_rotation_deg ? json_vector(*s.final_rotation_deg) : json(nullptr);
    j["final_tilt_deg"] = json_number(s.final_tilt_deg);
    j["final_depth"] = json_number(s.final_depth);
    return j;
  };
  json summary;
  summary["scenario"] = scenario.name;
  summary["feature_set"] = slvs::to_string(scenario.task.features);
  summary["period"] = T;
  summary["frames"] = image.frames;
  summary["image_loop"] = run_json(image.summary);
  summary["analytic_loop"] = run_json(analytic.summary);
  summary["final_difference"] = {{"position_mm", json_number(final_dpos)},
                                 {"rotation_deg", json_number(final_drot)}};
  summary["max_difference"] = {{"position_mm", json_number(max_dpos)},
                               {"rotation_deg", json_number(max_drot)}};
  summary["spot_error_px"] = {{"rms", json_number(image.spot_error_rms)},
                              {"p95", json_number(p95)},
                              {"max", json_number(image.spot_error_max)},
                              {"count", image.spot_errors}};
  summary["feature_error_rms"] = json_number(fe_n ? std::sqrt(fe2 / double(fe_n)) : kNaN);
  summary["wrong_associations"] = image.wrong_associations;
  summary["options"] = {{"seed", lo.render.seed},
                        {"read_noise", lo.render.read_noise},
                        {"electrons_per_grey", lo.render.electrons_per_grey},
                        {"beam_radius", lo.render.beam_radius},
                        {"supersampling", lo.render.supersampling},
                        {"tracking", lo.tracking},
                        {"centroid", "gaussian_fit"},
                        {"gate_px", lo.detector.gate}};

  CommandOutputs outputs(out, "validate");
  outputs.write("validate.csv", csv.str());
  outputs.write("summary.json", summary.dump(2) + "\n");
  outputs.write("scenario.toml", scenario_to_toml(scenario));
  if (!o.no_plot) {
    // One script, three plots, written into the staged directory.
    run_plot_script(plot_interpreter(), validate_plot_script(),
                    {outputs.file("validate.csv").string(), outputs.staging().string()},
                    outputs.file("error_norm.png"));
    for (const char* png : {"spot_error.png", "trajectory_difference.png", "error_norm.png"})
      outputs.add(png);
  }
  for (const auto& [frame, img] : drawn) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%05ld.png", frame);
    outputs.write(name, encode_png(img, "validate"));
  }
  outputs.commit();

  std::cout << "scenario '" << scenario.name << "': " << slvs::to_string(scenario.task.features)
            << " features, discrete period " << T << " s, " << image.frames << " frames\n";
  std::cout << "  image loop:    " << to_string(image.summary.reason)
            << (image.summary.detail.empty() ? "" : " (" + image.summary.detail + ")") << ", t "
            << fixed(image.summary.t_final, 2) << " s, final |e| "
            << fixed(image.summary.final_error_norm, 6) << "\n";
  std::cout << "  analytic loop: " << to_string(analytic.summary.reason) << ", t "
            << fixed(analytic.summary.t_final, 2) << " s, final |e| "
            << fixed(analytic.summary.final_error_norm, 6) << "\n";
  std::cout << "  final pose difference: " << fixed(final_dpos, 4) << " mm, "
            << fixed(final_drot, 5) << " deg (max over the run " << fixed(max_dpos, 3) << " mm, "
            << fixed(max_drot, 4) << " deg)\n";
  std::cout << "  spot error: rms " << fixed(image.spot_error_rms, 4) << " px, p95 "
            << fixed(p95, 4) << " px, max " << fixed(image.spot_error_max, 4) << " px over "
            << image.spot_errors << " detections; wrong associations " << image.wrong_associations
            << "\n";
  std::cout << "  wall-clock time per frame: render " << fixed(image.render_ms, 2) << " ms, detect "
            << fixed(image.detect_ms, 3) << " ms\n";
  std::cout << "  outputs: " << outputs.listing() << std::endl;
  return 0;
}

const Command<ValidateCliOptions> kValidate(
    "validate",
    "Run the closed loop on rendered images beside the analytic discrete loop and compare them "
    "(validate.csv, summary.json, plots, annotated frames)",
    [](CLI::App* sub, ValidateCliOptions* o) {
      add_scenario_input(*sub, o->input);
      add_out_option(*sub, o->out, "results/validate");
      sub->add_option("--frames", o->frames,
                      "Annotated frames to write (evenly spaced, and the last)")
          ->capture_default_str();
      add_image_options(*sub, o->loop.render, o->loop.detector);
      sub->add_flag_callback(
          "--no-tracking", [loop = &o->loop] { loop->tracking = false; },
          "Detect every frame without tracking windows");
      add_no_plot_flag(*sub, o->no_plot,
                       "spot_error.png, trajectory_difference.png, error_norm.png");
    },
    [](ValidateCliOptions* o) { return run_validate(*o); });

}  // namespace
}  // namespace slvs::cli
