// No command deletes or overwrites what slvs did not write (io/output_files.hpp, docs/cli.md
// "Outputs slvs may replace"): --out directories are replaced only when they are slvs output
// directories (marker .slvs-output) holding nothing else, or empty; the sweep/basin journals
// DIR.partial only when slvs made them; `slvs plot` and `slvs render` replace only files slvs
// wrote. Each refusal is exit 2 with one stderr line naming the path, before any work, and
// leaves everything as it was.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include <slvs/io/output_files.hpp>
#include <slvs/parallel/point_runner.hpp>
#include <slvs/vision/render.hpp>

#include "cli_fixture.hpp"

namespace {

namespace fs = std::filesystem;
using namespace slvs::testing;

const std::string kScenarioArg = "--scenario " + sh_quote(default_scenario_path());
const std::string kSimulate = "simulate " + kScenarioArg + " --set simulation.t_final=0.2";
const std::string kSweep = "sweep " + kScenarioArg + " --param controller.gain=1:2:2 --no-plot";
const std::string kBasin =
    "basin " + kScenarioArg + " --grid tilt_x=0:10:2 --grid tilt_y=0:0:1 --no-plot";

// Every entry below `dir`, relative, directories with a trailing '/'.
std::set<std::string> tree(const fs::path& dir) {
  std::set<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    std::string name = e.path().lexically_relative(dir).generic_string();
    if (e.is_directory() && !e.is_symlink()) name += '/';
    out.insert(name);
  }
  return out;
}

class OutputSafety : public CliFixture {
 protected:
  // A user's directory: `name`/notes.txt and `name`/sub/data.csv.
  void make_user_directory(const std::string& name) {
    fs::create_directories(dir_ / name / "sub");
    write_text(dir_ / name / "notes.txt", "mine");
    write_text(dir_ / name / "sub" / "data.csv", "1,2\n");
  }
  void expect_user_directory(const std::string& name) {
    EXPECT_EQ(tree(dir_ / name), (std::set<std::string>{"notes.txt", "sub/", "sub/data.csv"}));
    EXPECT_EQ(read_text(dir_ / name / "notes.txt"), "mine");
    EXPECT_EQ(read_text(dir_ / name / "sub" / "data.csv"), "1,2\n");
  }
  // Exit 2, one stderr line naming `path` and containing `why`, nothing on stdout.
  void expect_refusal(const RunResult& r, const std::string& path, const std::string& why) {
    expect_error_line(r, {path, why});
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
};

// ----------------------------------------------------------------------------- --out DIR

TEST_F(OutputSafety, UserDirectoryIsRefusedAndKept) {
  make_user_directory("out");
  for (const std::string& command : {kSimulate, std::string("demo"), kSweep, kBasin,
                                     "validate " + kScenarioArg + " --set simulation.t_final=0.2",
                                     "optimise " + kScenarioArg +
                                         " --objective conditioning --global-evals 50 "
                                         "--local-evals 50 --starts 1 --no-plot"}) {
    SCOPED_TRACE(command);
    expect_refusal(slvs(command + " --out out"), "out", "is not an slvs output directory");
    expect_user_directory("out");
    EXPECT_FALSE(fs::exists(dir_ / "out.partial"));
  }
  EXPECT_TRUE(leftovers().empty());
}

TEST_F(OutputSafety, SlvsOutputDirectoryIsReplaced) {
  ASSERT_EQ(slvs(kSimulate + " --out out").exit_code, 0);
  const std::string marker = read_text(dir_ / "out" / ".slvs-output");
  EXPECT_EQ(lines(marker),
            (std::vector<std::string>{"# slvs output directory: slvs wrote every entry listed "
                                      "below and replaces the directory as a whole",
                                      "command=simulate", "entry=scenario.toml",
                                      "entry=summary.json", "entry=trajectory.csv"}));
  const std::string first = read_text(dir_ / "out" / "trajectory.csv");
  ASSERT_EQ(slvs(kSimulate + " --set simulation.t_final=0.4 --out out").exit_code, 0);
  EXPECT_NE(read_text(dir_ / "out" / "trajectory.csv"), first);  // replaced
  EXPECT_EQ(tree(dir_ / "out"), (std::set<std::string>{".slvs-output", "scenario.toml",
                                                       "summary.json", "trajectory.csv"}));
  // Another command's output directory is an slvs output directory too.
  ASSERT_EQ(slvs(kSweep + " --quiet --out out").exit_code, 0);
  EXPECT_TRUE(fs::is_regular_file(dir_ / "out" / "sweep.csv"));
  EXPECT_FALSE(fs::exists(dir_ / "out" / "trajectory.csv"));
  EXPECT_NE(read_text(dir_ / "out" / ".slvs-output").find("command=sweep"), std::string::npos);
  EXPECT_TRUE(leftovers().empty());
}

TEST_F(OutputSafety, EmptyDirectoryIsUsed) {
  fs::create_directory(dir_ / "out");
  ASSERT_EQ(slvs(kSimulate + " --out out").exit_code, 0);
  EXPECT_TRUE(fs::is_regular_file(dir_ / "out" / "summary.json"));
  EXPECT_TRUE(leftovers().empty());
}

TEST_F(OutputSafety, FileAddedToAnOutputDirectoryIsRefusedAndKept) {
  ASSERT_EQ(slvs(kSimulate + " --out out").exit_code, 0);
  write_text(dir_ / "out" / "notes.txt", "mine");
  const std::set<std::string> before = tree(dir_ / "out");
  const std::string summary = read_text(dir_ / "out" / "summary.json");
  expect_refusal(slvs(kSimulate + " --out out"), "out", "holds 'notes.txt', which slvs did not");
  EXPECT_EQ(tree(dir_ / "out"), before);
  EXPECT_EQ(read_text(dir_ / "out" / "notes.txt"), "mine");
  EXPECT_EQ(read_text(dir_ / "out" / "summary.json"), summary);
  // In a subdirectory slvs did not make, too.
  fs::remove(dir_ / "out" / "notes.txt");
  fs::create_directory(dir_ / "out" / "mine");
  expect_refusal(slvs(kSimulate + " --out out"), "out", "holds 'mine/'");
  EXPECT_TRUE(fs::is_directory(dir_ / "out" / "mine"));
}

TEST_F(OutputSafety, FileOrSymlinkAtTheOutputPathIsRefused) {
  write_text(dir_ / "file", "mine");
  expect_refusal(slvs(kSimulate + " --out file"), "file", "exists and is not a directory");
  EXPECT_EQ(read_text(dir_ / "file"), "mine");
  // A link to a directory, even to an slvs output directory: the link is not slvs's.
  ASSERT_EQ(slvs(kSimulate + " --out real").exit_code, 0);
  fs::create_directory_symlink("real", dir_ / "link");
  const std::string summary = read_text(dir_ / "real" / "summary.json");
  expect_refusal(slvs(kSimulate + " --set simulation.t_final=0.4 --out link"), "link",
                 "is a symbolic link");
  EXPECT_TRUE(fs::is_symlink(dir_ / "link"));
  EXPECT_EQ(read_text(dir_ / "real" / "summary.json"), summary);
  EXPECT_TRUE(leftovers().empty());
}

// A directory of output directories is not itself one: `--out results` must not erase them.
TEST_F(OutputSafety, ParentOfOutputDirectoriesIsRefused) {
  ASSERT_EQ(slvs(kSimulate + " --out results/a").exit_code, 0);
  expect_refusal(slvs("demo --out results"), "results", "is not an slvs output directory");
  EXPECT_TRUE(fs::is_regular_file(dir_ / "results" / "a" / "summary.json"));
}

// ----------------------------------------------------------------------------- journals

TEST_F(OutputSafety, UserDirectoryAtTheJournalPathIsRefusedAndKept) {
  make_user_directory("S.partial");
  for (const std::string& command : {kSweep + " --out S", kSweep + " --resume --out S",
                                     kBasin + " --out S", kBasin + " --resume --out S"}) {
    SCOPED_TRACE(command);
    expect_refusal(slvs(command), "S.partial", "is not an slvs journal");
    expect_user_directory("S.partial");
    EXPECT_FALSE(fs::exists(dir_ / "S"));
  }
  fs::remove_all(dir_ / "S.partial");
  write_text(dir_ / "S.partial", "mine");
  expect_refusal(slvs(kSweep + " --resume --out S"), "S.partial", "exists and is not a directory");
  EXPECT_EQ(read_text(dir_ / "S.partial"), "mine");
  fs::remove(dir_ / "S.partial");
  make_user_directory("elsewhere");
  fs::create_directory_symlink("elsewhere", dir_ / "S.partial");
  expect_refusal(slvs(kBasin + " --resume --out S"), "S.partial", "is a symbolic link");
  EXPECT_TRUE(fs::is_symlink(dir_ / "S.partial"));
  expect_user_directory("elsewhere");
  EXPECT_TRUE(leftovers().empty());
}

TEST_F(OutputSafety, EmptyJournalDirectoryIsUsed) {
  fs::create_directory(dir_ / "S.partial");
  ASSERT_EQ(slvs(kSweep + " --quiet --out S").exit_code, 0);
  EXPECT_TRUE(fs::is_regular_file(dir_ / "S" / "sweep.csv"));
  EXPECT_FALSE(fs::exists(dir_ / "S.partial"));
}

// A file added to an interrupted run's journal survives its completion: only the journal's own
// files are deleted, and the directory stays (then refused, as a user's directory).
TEST_F(OutputSafety, FileAddedToAJournalSurvivesTheResume) {
  const int status = run_slvs(dir_,
                              {"basin", "--scenario", default_scenario_path(), "--grid",
                               "tilt_x=0:10:4", "--no-plot", "--quiet", "--out", "B"},
                              {{"SLVS_FAULT_KILL_AFTER_POINTS", "2"}});
  ASSERT_TRUE(killed_by(status, SIGKILL)) << read_text(dir_ / "bg.err");
  write_text(dir_ / "B.partial" / "notes.txt", "mine");
  const std::string basin =
      "basin " + kScenarioArg + " --grid tilt_x=0:10:4 --no-plot --quiet --out B";
  const RunResult r = slvs(basin + " --resume");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::is_regular_file(dir_ / "B" / "basin.csv"));
  EXPECT_EQ(tree(dir_ / "B.partial"), std::set<std::string>{"notes.txt"});
  EXPECT_EQ(read_text(dir_ / "B.partial" / "notes.txt"), "mine");
  expect_refusal(slvs(basin), "B.partial", "is not an slvs journal");
}

// ----------------------------------------------------------------------------- single files

TEST_F(OutputSafety, PlotReplacesOnlyItsOwnPlot) {
  ASSERT_EQ(slvs(kSimulate + " --out sim").exit_code, 0);
  ASSERT_EQ(slvs("plot sim").exit_code, 0);
  EXPECT_NE(read_text(dir_ / "sim" / ".slvs-output").find("entry=plot.png"), std::string::npos);
  ASSERT_EQ(slvs("plot sim").exit_code, 0);  // its own plot: replaced
  // Listed in the marker, so the next run replaces the directory.
  ASSERT_EQ(slvs(kSimulate + " --out sim").exit_code, 0);
  EXPECT_FALSE(fs::exists(dir_ / "sim" / "plot.png"));

  // A user's directory with a trajectory.csv and a plot.png of their own.
  fs::create_directory(dir_ / "mine");
  fs::copy_file(dir_ / "sim" / "trajectory.csv", dir_ / "mine" / "trajectory.csv");
  write_text(dir_ / "mine" / "plot.png", "my picture");
  expect_refusal(slvs("plot mine"), "mine/plot.png", "slvs did not write it");
  EXPECT_EQ(read_text(dir_ / "mine" / "plot.png"), "my picture");
  // Without a plot.png, plot adds one (nothing is replaced).
  fs::remove(dir_ / "mine" / "plot.png");
  ASSERT_EQ(slvs("plot mine").exit_code, 0);
  EXPECT_EQ(read_text(dir_ / "mine" / "plot.png").substr(1, 3), "PNG");
  EXPECT_FALSE(fs::exists(dir_ / "mine" / ".slvs-output"));
  EXPECT_TRUE(leftovers().empty());
}

TEST_F(OutputSafety, RenderReplacesOnlyItsOwnFrame) {
  const std::string render = "render " + kScenarioArg + " --out frame.png";
  ASSERT_EQ(slvs(render).exit_code, 0);
  const std::string frame = read_text(dir_ / "frame.png");
  ASSERT_EQ(slvs(render + " --pose desired").exit_code, 0);  // its own frame: replaced
  EXPECT_FALSE(read_text(dir_ / "frame.png") == frame);
  // A PNG slvs did not write (no tag) is refused, so is a link to one it wrote.
  const std::string mine = slvs::encode_png(cv::Mat(4, 4, CV_8UC1, cv::Scalar(7)), "test");
  write_text(dir_ / "mine.png", mine);
  expect_refusal(slvs("render " + kScenarioArg + " --out mine.png"), "mine.png",
                 "not a frame written by slvs render");
  EXPECT_TRUE(read_text(dir_ / "mine.png") == mine);
  fs::copy_file(dir_ / "frame.png", dir_ / "copy.png");
  fs::create_symlink("copy.png", dir_ / "link.png");
  expect_refusal(slvs("render " + kScenarioArg + " --out link.png"), "link.png",
                 "is a symbolic link");
  EXPECT_TRUE(fs::is_symlink(dir_ / "link.png"));
  EXPECT_TRUE(leftovers().empty());
}

// ----------------------------------------------------------------------------- library

// The target is checked again at commit: what appeared meanwhile is kept.
TEST_F(OutputSafety, CommitChecksTheTargetAgain) {
  {
    slvs::StagedDirectory staged(dir_ / "a", "test");
    write_text(staged.file("x.txt"), "new");
    fs::create_directory(dir_ / "a");
    write_text(dir_ / "a" / "notes.txt", "mine");
    EXPECT_THROW(staged.commit(), slvs::OutputError);
  }
  EXPECT_EQ(tree(dir_ / "a"), std::set<std::string>{"notes.txt"});
  {
    slvs::StagedDirectory first(dir_ / "b", "test");
    write_text(first.file("x.txt"), "old");
    first.commit();
  }
  {
    slvs::StagedDirectory staged(dir_ / "b", "test");
    write_text(staged.file("x.txt"), "new");
    write_text(dir_ / "b" / "notes.txt", "mine");
    try {
      staged.commit();
      ADD_FAILURE() << "committed over a user's file";
    } catch (const slvs::OutputError& e) {
      EXPECT_NE(std::string(e.what()).find("holds 'notes.txt'"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(tree(dir_ / "b"), (std::set<std::string>{".slvs-output", "notes.txt", "x.txt"}));
  EXPECT_EQ(read_text(dir_ / "b" / "x.txt"), "old");
  EXPECT_TRUE(leftovers().empty());
}

// Temporary names are fresh: an existing path that happens to have the next name is skipped,
// not removed.
TEST_F(OutputSafety, TemporaryNamesNeverReuseAnExistingPath) {
  const fs::path probe = slvs::create_temporary_file(dir_ / "probe");
  const std::string name = probe.filename().string();  // probe.tmp-<pid>-<n>
  const unsigned long n = std::stoul(name.substr(name.rfind('-') + 1));
  const std::string pid = std::to_string(::getpid());
  for (unsigned long k = n + 1; k <= n + 3; ++k) {
    const std::string suffix = pid + "-" + std::to_string(k);
    fs::create_directory(dir_ / ("out.tmp-" + suffix));
    write_text(dir_ / ("out.tmp-" + suffix) / "mine.txt", "mine");
  }
  write_text(dir_ / ("f.txt.tmp-" + pid + "-" + std::to_string(n + 4)), "mine too");
  {
    slvs::StagedDirectory staged(dir_ / "out", "test");  // takes n + 1 .. n + 3: skipped
    write_text(staged.file("x.txt"), "x");
    staged.commit();
  }
  slvs::write_file_atomic(dir_ / "f.txt", "content");
  for (unsigned long k = n + 1; k <= n + 3; ++k)
    EXPECT_EQ(read_text(dir_ / ("out.tmp-" + pid + "-" + std::to_string(k)) / "mine.txt"), "mine");
  EXPECT_EQ(read_text(dir_ / ("f.txt.tmp-" + pid + "-" + std::to_string(n + 4))), "mine too");
  EXPECT_EQ(read_text(dir_ / "out" / "x.txt"), "x");
  EXPECT_EQ(read_text(dir_ / "f.txt"), "content");
}

TEST(OutputRefusal, Cases) {
  const fs::path dir = fs::temp_directory_path() / ("slvs_refusal_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "empty");
  EXPECT_EQ(slvs::output_directory_refusal(dir / "absent"), "");
  EXPECT_EQ(slvs::output_directory_refusal(dir / "empty"), "");
  fs::create_directories(dir / "out" / "sub");
  write_text(dir / "out" / "a.csv", "1");
  write_text(dir / "out" / "sub" / "b.csv", "2");
  EXPECT_NE(slvs::output_directory_refusal(dir / "out"), "");  // no marker
  write_text(dir / "out" / ".slvs-output",
             slvs::output_marker_text({"test", {"a.csv", "sub/", "sub/b.csv"}}));
  EXPECT_EQ(slvs::output_directory_refusal(dir / "out"), "");
  write_text(dir / "out" / ".slvs-output", "a.csv\nsub/\nsub/b.csv\n");  // not a marker
  EXPECT_NE(slvs::output_directory_refusal(dir / "out"), "");
  write_text(dir / "out" / ".slvs-output", slvs::output_marker_text({"test", {"a.csv", "sub/"}}));
  EXPECT_EQ(slvs::output_directory_refusal(dir / "out"),
            "holds 'sub/b.csv', which slvs did not write; move it away or choose another output "
            "directory");
  EXPECT_EQ(slvs::output_file_refusal(dir / "out", "a.csv"), "");
  EXPECT_EQ(slvs::output_file_refusal(dir / "out", "new.png"), "");
  EXPECT_NE(slvs::output_file_refusal(dir / "out", "sub"), "");  // not a regular file
  write_text(dir / "out" / "c.csv", "3");
  EXPECT_NE(slvs::output_file_refusal(dir / "out", "c.csv"), "");
  fs::remove_all(dir);
}

}  // namespace
