// Closed loop on rendered images (vision/image_loop.hpp) against the analytic discrete loop, its
// stops on bad frames, and the `slvs render` / `slvs validate` commands (docs/images.md).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <vector>

#include <slvs/scenario/scenario_toml.hpp>
#include <slvs/vision/image_loop.hpp>

#include "cli_fixture.hpp"
#include "image_builders.hpp"

namespace slvs {
namespace {

namespace fs = std::filesystem;
using slvs::testing::paint_blob;

ServoSystem discrete_default(std::vector<std::string> overrides = {}) {
  overrides.insert(overrides.begin(), "simulation.mode=\"discrete\"");
  return build_servo_system(parse_scenario(default_scenario_toml(), overrides, "default.toml"));
}

double position_mm(const Pose<double>& a, const Pose<double>& b) {
  return 1000.0 * (a.p - b.p).norm();
}
double rotation_deg(const Pose<double>& a, const Pose<double>& b) {
  return so3_log<double>(Eigen::Matrix3d(a.R.transpose() * b.R)).norm() / kDegToRad;
}

// The loop stopped at a frame the detector refused, the reason's detail starting with `detail`.
void expect_detection_failed(const ImageLoopResult& r, const std::string& detail) {
  EXPECT_EQ(r.summary.reason, slvs::StopReason::kDetectionFailed);
  EXPECT_EQ(r.summary.detail.rfind(detail, 0), 0u) << r.summary.detail;
}

// The requirement: in the default scenario (discrete, period 0.04 s), the loop on images ends
// within 1 mm and 0.1 deg of the analytic loop's final pose. The analytic loop converges
// (|e| < 1e-6) at 12.96 s; the image loop's |e| stays at the noise floor (~1e-3), so it runs to
// t_final = 20 s.
TEST(ImageLoop, ConvergesToTheAnalyticPose) {
  const ServoSystem sys = discrete_default();
  const SimulationResult analytic = simulate(sys);
  ASSERT_TRUE(analytic.summary.converged);
  ImageLoopOptions o;
  o.record_samples = false;
  const ImageLoopResult image = simulate_image_loop(sys, o);
  EXPECT_EQ(image.summary.reason, slvs::StopReason::kTimeLimit) << image.summary.detail;
  EXPECT_EQ(image.frames, 501);
  EXPECT_EQ(image.wrong_associations, 0);
  EXPECT_LT(image.spot_error_rms, 0.05);
  EXPECT_LT(image.summary.final_error_norm, 5e-3);
  const Pose<double>& a = analytic.samples.back().pose;
  const Pose<double>& b = image.samples.back().pose;
  const double dp = position_mm(a, b), dr = rotation_deg(a, b);
  EXPECT_LT(dp, 1.0);
  EXPECT_LT(dr, 0.1);
  EXPECT_NEAR(image.summary.final_tilt_deg, 0.0, 0.02);
  EXPECT_NEAR(image.summary.final_depth, 0.6, 2e-4);
  RecordProperty("final_position_difference_mm", std::to_string(dp));
  RecordProperty("final_rotation_difference_deg", std::to_string(dr));
  std::printf("[ info ] final difference %.4f mm, %.5f deg; spot rms %.4f px over %ld\n", dp, dr,
              image.spot_error_rms, image.spot_errors);
}

// The first frames follow the analytic loop closely; the samples carry what validate reports.
TEST(ImageLoop, SamplesMatchTheAnalyticLoopStepByStep) {
  const ServoSystem sys = discrete_default({"simulation.t_final=0.4"});
  const SimulationResult analytic = simulate(sys);
  const ImageLoopResult image = simulate_image_loop(sys);
  ASSERT_EQ(image.samples.size(), 11u);
  ASSERT_EQ(analytic.samples.size(), 11u);
  for (std::size_t i = 0; i < 11; ++i) {
    const ImageLoopSample& s = image.samples[i];
    EXPECT_NEAR(s.t, 0.04 * double(i), 1e-12);
    EXPECT_TRUE(s.evaluation.valid);
    EXPECT_LT(position_mm(s.pose, analytic.samples[i].pose), 0.2);
    ASSERT_EQ(s.s_true.size(), s.evaluation.s.size());
    EXPECT_LT((s.evaluation.s - s.s_true).norm(), 0.02);  // decoupled: 1/x amplifies px noise
    for (double e : s.spot_error) EXPECT_LT(e, 0.2);
  }
  EXPECT_EQ(image.summary.reason, slvs::StopReason::kTimeLimit);
}

TEST(ImageLoop, DeterministicGivenTheSeed) {
  const ServoSystem sys = discrete_default({"simulation.t_final=0.2"});
  const ImageLoopResult a = simulate_image_loop(sys), b = simulate_image_loop(sys);
  ImageLoopOptions other;
  other.render.seed = 5;
  const ImageLoopResult c = simulate_image_loop(sys, other);
  EXPECT_EQ(a.samples.back().pose.p, b.samples.back().pose.p);
  EXPECT_EQ(a.samples.back().pose.R, b.samples.back().pose.R);
  EXPECT_NE(a.samples.back().pose.p, c.samples.back().pose.p);
}

// A stray bright blob appears on laser 2's epipolar line, 15 px from its spot (inside the
// tracking window): the detector cannot tell them apart and the loop stops, never running on a
// possibly wrong association.
TEST(ImageLoop, StopsOnAnAmbiguousStrayBlob) {
  for (bool tracking : {true, false}) {
    const ServoSystem sys = discrete_default();
    ImageLoopOptions o;
    o.tracking = tracking;
    std::optional<Eigen::Vector2d> spot2;
    o.on_frame = [&](const ImageLoopSample& s, const cv::Mat&) { spot2 = s.truth[1].pixel; };
    o.disturb = [&](long frame, cv::Mat& image) {
      if (frame >= 5 && spot2) paint_blob(image, *spot2 + Eigen::Vector2d(0.0, 15.0), 1.0, 140.0);
    };
    const ImageLoopResult r = simulate_image_loop(sys, o);
    expect_detection_failed(r, "laser 2 ambiguous: 2 blobs within 20 px");
    EXPECT_NE(r.summary.detail.find("(true spot 2: visible)"), std::string::npos);
    EXPECT_EQ(r.frames, 6);
    EXPECT_EQ(r.wrong_associations, 0);
    EXPECT_FALSE(r.samples.back().evaluation.valid);
    EXPECT_TRUE(r.samples.back().evaluation.v_applied.isZero());
  }
}

// With tracking, a stray blob on the line but outside the window is ignored and the loop goes on.
TEST(ImageLoop, TrackingIgnoresAStrayBlobFarFromTheSpot) {
  const ServoSystem sys = discrete_default({"simulation.t_final=0.6"});
  ImageLoopOptions o;
  std::optional<Eigen::Vector2d> spot2;
  o.on_frame = [&](const ImageLoopSample& s, const cv::Mat&) { spot2 = s.truth[1].pixel; };
  o.disturb = [&](long frame, cv::Mat& image) {
    if (frame >= 5 && spot2) paint_blob(image, *spot2 + Eigen::Vector2d(0.0, 60.0), 1.0, 140.0);
  };
  const ImageLoopResult r = simulate_image_loop(sys, o);
  EXPECT_EQ(r.summary.reason, slvs::StopReason::kTimeLimit) << r.summary.detail;
  EXPECT_EQ(r.wrong_associations, 0);
  EXPECT_TRUE(r.samples.back().detection.tracked);
  ASSERT_EQ(r.samples.back().detection.rejected.size(), 1u);
  EXPECT_EQ(r.samples.back().detection.rejected[0].reason, BlobRejection::kOutsideTrack);
}

TEST(ImageLoop, StopsWhenASpotDisappears) {
  const ServoSystem sys = discrete_default();
  ImageLoopOptions o;
  o.disturb = [](long frame, cv::Mat& image) {
    if (frame == 3) image(cv::Rect(0, 180, 300, 120)).setTo(cv::Scalar(72));  // hides spot 3
  };
  const ImageLoopResult r = simulate_image_loop(sys, o);
  expect_detection_failed(r, "laser 3 missing");
  EXPECT_EQ(r.frames, 4);
  EXPECT_EQ(r.wrong_associations, 0);
}

// A camera 455 px wide with u0 = 320: at the desired depth spot 1 sits 1.7 px from the right
// border, so on the way the loop meets a spot cut by the border and stops there.
TEST(ImageLoop, StopsWhenASpotIsCutByTheBorder) {
  const ServoSystem sys = discrete_default({"camera.width=455"});
  const ImageLoopResult r = simulate_image_loop(sys);
  expect_detection_failed(r, "laser 1 cut_by_border");
  EXPECT_GT(r.frames, 10);
  EXPECT_EQ(r.wrong_associations, 0);
}

TEST(ImageLoop, SaturatedSpotsStopUnlessAccepted) {
  const ServoSystem sys = discrete_default({"simulation.t_final=0.2"});
  ImageLoopOptions o;
  o.render.laser_irradiance = 4.0;
  const ImageLoopResult r = simulate_image_loop(sys, o);
  expect_detection_failed(r, "laser 1 saturated");
  EXPECT_EQ(r.frames, 1);
  o.accept_saturated = true;
  const ImageLoopResult accepted = simulate_image_loop(sys, o);
  EXPECT_EQ(accepted.summary.reason, slvs::StopReason::kTimeLimit) << accepted.summary.detail;
  for (const auto& s : accepted.samples)
    for (double e : s.spot_error) EXPECT_LT(e, 0.3);
}

TEST(ImageLoop, SavesFrames) {
  const ServoSystem sys = discrete_default({"simulation.t_final=0.4"});
  const fs::path dir =
      fs::temp_directory_path() / ("slvs_test_image_loop_frames_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  ImageLoopOptions o;
  o.frame_directory = dir;
  o.frame_stride = 5;
  const ImageLoopResult r = simulate_image_loop(sys, o);
  EXPECT_EQ(r.frames, 11);
  for (const char* name : {"frame_00000.png", "frame_00005.png", "frame_00010.png"}) {
    const cv::Mat img = cv::imread((dir / name).string(), cv::IMREAD_UNCHANGED);
    EXPECT_EQ(img.type(), CV_8UC1) << name;
    EXPECT_EQ(img.cols, 640);
  }
  EXPECT_FALSE(fs::exists(dir / "frame_00001.png"));
  fs::remove_all(dir);
}

TEST(ImageLoop, BadInput) {
  Scenario s = parse_scenario(default_scenario_toml(), {}, "default.toml");
  s.task.features = FeatureSetKind::kObjectPoints;
  s.task.points = {Eigen::Vector3d(0.1, 0.1, 0), Eigen::Vector3d(-0.1, 0.1, 0),
                   Eigen::Vector3d(-0.1, -0.1, 0), Eigen::Vector3d(0.1, -0.1, 0)};
  s.task.desired_position = Eigen::Vector3d(0, 0, -0.6);
  s.task.desired_rotation_deg = Eigen::Vector3d::Zero();
  s.task.initial_position = Eigen::Vector3d(0, 0, -0.8);
  s.task.initial_rotation_deg = Eigen::Vector3d::Zero();
  validate_scenario(s);
  EXPECT_THROW(simulate_image_loop(build_servo_system(s)), ServoError);
  ImageLoopOptions o;
  o.render.supersampling = 0;
  EXPECT_THROW(simulate_image_loop(discrete_default(), o), std::invalid_argument);
}

// ---- The commands. ----

class ImageCommands : public slvs::testing::CliFixture {
 protected:
  slvs::testing::RunResult run(const std::string& args) const { return slvs(args); }
  const std::string scenario_ = slvs::testing::default_scenario_path();
};

TEST_F(ImageCommands, RenderWritesAFrame) {
  const auto r = run("render --scenario '" + scenario_ + "' --out frame.png");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const cv::Mat img = cv::imread((dir_ / "frame.png").string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(img.type(), CV_8UC1);
  EXPECT_EQ(img.cols, 640);
  EXPECT_EQ(img.rows, 480);
  EXPECT_NE(r.out.find("spot 1: visible        (394.391, 240.000) px"), std::string::npos) << r.out;
  const auto a = run("render --scenario '" + scenario_ + "' --out annotated.png --annotate");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_NE(a.out.find("detection: every spot detected"), std::string::npos) << a.out;
  EXPECT_EQ(cv::imread((dir_ / "annotated.png").string(), cv::IMREAD_UNCHANGED).type(), CV_8UC3);
}

TEST_F(ImageCommands, RenderErrorsLeaveNothing) {
  for (const std::string& args : std::vector<std::string>{
           "render --scenario missing.toml --out frame.png",
           "render --scenario '" + scenario_ + "' --out frame.png --noise -1",
           "render --scenario '" + scenario_ + "' --out frame.png --set task.desired_depth=-1",
           "render --scenario '" + scenario_ + "' --out no/such/dir/frame.png",
           "render --scenario '" + scenario_ +
               "' --out frame.png --set 'task.initial_position=[0,0,1]'"}) {
    const auto r = run(args);
    EXPECT_EQ(r.exit_code, 2) << args;
    EXPECT_EQ(r.err.rfind("slvs: error: ", 0), 0u) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_TRUE(entries().empty()) << args;
  }
}

TEST_F(ImageCommands, ValidateWritesEveryOutput) {
  const auto r = run("validate --scenario '" + scenario_ +
                     "' --out v --frames 2 --set simulation.t_final=0.4");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expect_files(
      "v", {"validate.csv", "summary.json", "scenario.toml", "spot_error.png",
            "trajectory_difference.png", "error_norm.png", "frame_00000.png", "frame_00010.png"});
  const auto summary = read_json("v/summary.json");
  EXPECT_EQ(summary["frames"], 11);
  EXPECT_EQ(summary["image_loop"]["reason"], "time_limit");
  EXPECT_EQ(summary["analytic_loop"]["reason"], "time_limit");
  EXPECT_EQ(summary["wrong_associations"], 0);
  EXPECT_LT(summary["spot_error_px"]["rms"].get<double>(), 0.05);
  EXPECT_LT(summary["final_difference"]["position_mm"].get<double>(), 1.0);
  const std::string csv = slvs::testing::read_text(dir_ / "v" / "validate.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 12);
  EXPECT_EQ(csv.rfind("frame,t,px,py,pz,rx,ry,rz,ref_px", 0), 0u);
  EXPECT_NE(r.out.find("outputs: v/ (validate.csv"), std::string::npos) << r.out;
}

TEST_F(ImageCommands, ValidateErrorsLeaveNothing) {
  for (const std::string& args : std::vector<std::string>{
           "validate --scenario missing.toml --out v",
           "validate --scenario '" + scenario_ +
               "' --out v --set 'task.features=\"object_points\"'",
           "validate --scenario '" + scenario_ + "' --out v --supersampling 0",
           "validate --scenario '" + scenario_ + "' --out v --frames -1",
           "validate --scenario '" + scenario_ + "' --out v --set simulation.period=-0.1"}) {
    const auto r = run(args);
    EXPECT_EQ(r.exit_code, 2) << args;
    EXPECT_EQ(r.err.rfind("slvs: error: ", 0), 0u) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_TRUE(entries().empty()) << args;
  }
}

}  // namespace
}  // namespace slvs
