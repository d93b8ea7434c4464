// slvs scan and slvs decode as a user runs them (docs/cli.md, docs/coded_light.md): the files of a
// scan, decoding the scan's own frames, bad input (one error line, exit 2, nothing written) and
// an existing directory slvs did not write.
//
// Cheap: scan_plane.toml shrunk to a 320 x 240 camera of the same field of view, supersampling 1.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "cli_fixture.hpp"

namespace slvs::testing {
namespace {

const std::string kPlane = std::string(SLVS_SOURCE_DIR) + "/scenarios/scan_plane.toml";
const std::string kSmall =
    " --set camera.width=320 --set camera.height=240 --set camera.fx=480 --set camera.fy=480"
    " --set camera.u0=160 --set camera.v0=120 --set scan.supersampling=1";
const std::string kScenario = " --scenario " + sh_quote(kPlane) + kSmall;

// The header of correspondences.csv (coded/scan_files.hpp).
const std::string kColumns = "cam_col,cam_row,proj_col,proj_row,confidence,x,y,z";
const std::string kTruthColumns = ",true_proj_col,true_proj_row,error_mm,wrong_code";

std::string numbered(int i) {
  char name[16];
  std::snprintf(name, sizeof name, "%03d.png", i);
  return name;
}

// The first `n` cells of a CSV line, joined again.
std::string first_cells(const std::string& line, std::size_t n) {
  const std::vector<std::string> cells = split(line);
  std::string out;
  for (std::size_t i = 0; i < n && i < cells.size(); ++i) out += (i ? "," : "") + cells[i];
  return out;
}

class ScanCliTest : public CliFixture {
 protected:
  // `slvs scan --pattern gray` of the shrunk plane into dir_ / out.
  void scan_gray(const std::string& out) const {
    const RunResult r = slvs("scan" + kScenario + " --pattern gray --out " + out);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    ASSERT_TRUE(r.err.empty()) << r.err;
  }

  // A copy of dir_ / from as dir_ / to, each image passed through `change`.
  void copy_frames(const std::string& from, const std::string& to,
                   const std::function<cv::Mat(const cv::Mat&)>& change) const {
    fs::create_directories(dir_ / to);
    for (const auto& e : fs::directory_iterator(dir_ / from)) {
      const cv::Mat image = cv::imread(e.path().string(), cv::IMREAD_UNCHANGED);
      ASSERT_FALSE(image.empty()) << e.path();
      ASSERT_TRUE(cv::imwrite((dir_ / to / e.path().filename()).string(), change(image)));
    }
  }
};

// ---- 1. the files of a scan -----------------------------------------------------------------

TEST_F(ScanCliTest, ScanWritesEveryOutput) {
  scan_gray("D");
  expect_files("D", {"correspondences.csv", "points.ply", "decoded.png", "error.png",
                     "summary.json", "scenario.toml"});
  const nlohmann::json s = read_json("D/summary.json");
  for (const char* key : {"pattern", "frames", "points", "coverage", "wrong_codes", "rms_error_mm",
                          "max_error_mm", "projector_width", "projector_height", "seconds"})
    EXPECT_TRUE(s.contains(key)) << key;
  EXPECT_EQ(s["pattern"], "gray");
  EXPECT_EQ(s["frames"], 12);  // 10 Gray bits of 1024 columns, white, black
  EXPECT_EQ(s["projector_width"], 1024);
  EXPECT_EQ(s["projector_height"], 768);
  EXPECT_TRUE(s["seconds"].is_number());
  EXPECT_GT(s["seconds"].get<double>(), 0.0);
  // As test_scan.cpp measures on the same scan: coverage 0.685, no wrong code, rms 0.715 mm.
  EXPECT_GT(s["coverage"].get<double>(), 0.6);
  EXPECT_LE(s["coverage"].get<double>(), 1.0);
  EXPECT_EQ(s["wrong_codes"].get<double>(), 0.0);
  EXPECT_LT(s["rms_error_mm"].get<double>(), 1.0);
  EXPECT_GE(s["max_error_mm"].get<double>(), s["rms_error_mm"].get<double>());

  // patterns/NNN.png (projector size) and frames/NNN.png (camera size), as many as frames.
  const int frames = s["frames"];
  for (const char* folder : {"patterns", "frames"}) {
    std::size_t n = 0;
    for (const auto& e : fs::directory_iterator(dir_ / "D" / folder)) ++n, (void)e;
    EXPECT_EQ(n, std::size_t(frames)) << folder;
  }
  for (int i = 0; i < frames; ++i) {
    const cv::Mat p =
        cv::imread((dir_ / "D/patterns" / numbered(i)).string(), cv::IMREAD_UNCHANGED);
    const cv::Mat f = cv::imread((dir_ / "D/frames" / numbered(i)).string(), cv::IMREAD_UNCHANGED);
    EXPECT_EQ(p.size(), cv::Size(1024, 768)) << i;
    EXPECT_EQ(f.size(), cv::Size(320, 240)) << i;
    EXPECT_EQ(f.type(), CV_8UC3) << i;  // scan.camera = "colour"
  }
  for (const char* png : {"decoded.png", "error.png"}) {
    expect_png(dir_ / "D" / png);
    EXPECT_EQ(cv::imread((dir_ / "D" / png).string()).size(), cv::Size(320, 240)) << png;
  }

  // correspondences.csv: the header, one row per decoded pixel; its error_mm agree with the
  // summary (rms over the correct codes, to 1e-9 relative: the CSV numbers round-trip).
  const std::vector<std::string> rows = lines(read_text(dir_ / "D/correspondences.csv"));
  ASSERT_GE(rows.size(), 2u);
  EXPECT_EQ(rows[0], kColumns + kTruthColumns);
  EXPECT_EQ(long(rows.size()) - 1, s["decoded_pixels"].get<long>());
  long triangulated = 0, correct = 0;
  double sum2 = 0.0, max_error = 0.0;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const std::vector<std::string> c = split(rows[i]);
    ASSERT_EQ(c.size(), 12u) << rows[i];
    if (!c[5].empty()) ++triangulated;
    if (c[11] == "0" && !c[10].empty()) {
      const double e = std::stod(c[10]);
      sum2 += e * e, ++correct, max_error = std::max(max_error, e);
    }
  }
  EXPECT_EQ(triangulated, s["points"].get<long>());
  ASSERT_GT(correct, 0);
  EXPECT_NEAR(std::sqrt(sum2 / double(correct)), s["rms_error_mm"].get<double>(),
              1e-9 * s["rms_error_mm"].get<double>());
  EXPECT_NEAR(max_error, s["max_error_mm"].get<double>(), 1e-9 * max_error);

  // points.ply: as many vertices as points, each line x y z confidence.
  const std::vector<std::string> ply = lines(read_text(dir_ / "D/points.ply"));
  ASSERT_GE(ply.size(), 2u);
  EXPECT_EQ(ply[0], "ply");
  long declared = -1;
  std::size_t body = 0;
  for (std::size_t i = 0; i < ply.size(); ++i) {
    if (ply[i].rfind("element vertex ", 0) == 0) declared = std::stol(ply[i].substr(15));
    if (ply[i] == "end_header") body = i + 1;
  }
  ASSERT_GT(body, 0u);
  EXPECT_EQ(declared, s["points"].get<long>());
  EXPECT_EQ(long(ply.size() - body), s["points"].get<long>());
  EXPECT_EQ(split(ply[body], ' ').size(), 4u) << ply[body];
  EXPECT_TRUE(leftovers().empty());
}

// ---- 2. decoding the scan's frames ------------------------------------------------------------

TEST_F(ScanCliTest, DecodeOfTheScansFramesGivesTheSameCorrespondences) {
  scan_gray("D");
  const RunResult r = slvs("decode --pattern gray --frames D/frames" + kScenario + " --out E");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expect_files(
      "E", {"correspondences.csv", "points.ply", "decoded.png", "summary.json", "scenario.toml"});
  EXPECT_FALSE(fs::exists(dir_ / "E/error.png"));
  EXPECT_FALSE(fs::exists(dir_ / "E/frames"));
  const std::vector<std::string> scan = lines(read_text(dir_ / "D/correspondences.csv"));
  const std::vector<std::string> decode = lines(read_text(dir_ / "E/correspondences.csv"));
  ASSERT_EQ(decode.size(), scan.size());
  EXPECT_EQ(decode[0], kColumns);  // no truth columns
  long differ = 0;
  for (std::size_t i = 1; i < scan.size(); ++i) differ += decode[i] != first_cells(scan[i], 8);
  EXPECT_EQ(differ, 0);
  EXPECT_EQ(read_text(dir_ / "E/points.ply"), read_text(dir_ / "D/points.ply"));
  const nlohmann::json s = read_json("E/summary.json");
  EXPECT_EQ(s["ground_truth"], false);
  EXPECT_EQ(s["points"], read_json("D/summary.json")["points"]);
  EXPECT_TRUE(s["coverage"].is_null());
  EXPECT_TRUE(s["rms_error_mm"].is_null());
  EXPECT_TRUE(leftovers().empty());
}

// ---- 3. bad input -----------------------------------------------------------------------------

TEST_F(ScanCliTest, BadInputFailsCleanly) {
  scan_gray("D");
  // Frame sets: one frame missing; a gap (005 missing, 012 added); every frame half size; grey
  // frames of nary_gray (a colour pattern).
  fs::copy(dir_ / "D/frames", dir_ / "missing");
  fs::remove(dir_ / "missing/011.png");
  fs::copy(dir_ / "D/frames", dir_ / "gap");
  fs::rename(dir_ / "gap/005.png", dir_ / "gap/012.png");
  copy_frames("D/frames", "small", [](const cv::Mat& f) {
    cv::Mat g;
    cv::resize(f, g, cv::Size(160, 120), 0, 0, cv::INTER_AREA);
    return g;
  });
  const RunResult nary = slvs("scan" + kScenario + " --pattern nary_gray --out N");
  ASSERT_EQ(nary.exit_code, 0) << nary.err;
  copy_frames("N/frames", "grey", [](const cv::Mat& f) {
    cv::Mat g;
    cv::cvtColor(f, g, cv::COLOR_BGR2GRAY);
    return g;
  });
  // The genuine colour frames decode (the gray ones: DecodeOfTheScansFramesGivesTheSame...).
  const RunResult ok =
      slvs("decode --pattern nary_gray --frames N/frames" + kScenario + " --out ok");
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_TRUE(ok.err.empty()) << ok.err;
  const std::set<std::string> keep = {"D", "N", "missing", "gap", "small", "grey", "ok"};

  const std::string decode = "decode --pattern gray" + kScenario + " --frames ";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"scan" + kScenario + " --pattern nope", "--pattern"},
      {"scan" + kScenario + " --set 'scan.pattern=\"nope\"'", "scan.pattern"},
      {"scan" + kScenario + " --set 'projector.rotation_deg=[0.0, 120.0, 0.0]'",
       "projector: the projector does not light"},
      {decode + "missing", "needs 12 frames (000.png ...), found 11"},
      {decode + "gap", "frame 5 is missing"},
      {decode + "small", "160x120"},
      {decode + "nowhere", "--frames: nowhere is not a directory"},
      {"decode --pattern nary_gray" + kScenario + " --frames grey", "colour"},
  };
  for (const auto& [args, what] : cases) {
    SCOPED_TRACE(args);
    const RunResult r = slvs(args + " --out X/nested");
    expect_error_line(r, what);
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_EQ(entries(keep), std::vector<std::string>{});  // no X, no staging directory
    EXPECT_TRUE(leftovers().empty());
  }
}

// ---- 4. a directory slvs did not write --------------------------------------------------------

TEST_F(ScanCliTest, ForeignOutputDirectoryIsRefusedAndLeftUntouched) {
  fs::create_directories(dir_ / "mine");
  write_text(dir_ / "mine/notes.txt", "my notes\n");
  for (const std::string& command :
       {"scan" + kScenario + " --pattern gray --out mine",
        "decode --pattern gray --frames mine" + kScenario + " --out mine"}) {
    SCOPED_TRACE(command);
    const RunResult r = slvs(command);
    expect_error_line(r, std::vector<std::string>{"output directory 'mine'",
                                                  "slvs does not delete what it did not write"});
    EXPECT_TRUE(r.out.empty()) << r.out;
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_ / "mine"))
      names.push_back(e.path().filename().string());
    EXPECT_EQ(names, std::vector<std::string>{"notes.txt"});
    EXPECT_EQ(read_text(dir_ / "mine/notes.txt"), "my notes\n");
    EXPECT_EQ(entries(), std::vector<std::string>{"mine"});
    EXPECT_TRUE(leftovers().empty());
  }
}

}  // namespace
}  // namespace slvs::testing
