// `slvs sweep` and `slvs basin` under mpirun (parallel/point_runner.hpp): two ranks give the same
// CSV, byte for byte, as one process; only rank 0 writes and reports; a run that crashed at a
// known point (fault injection) can be resumed under MPI, and an MPI run by one process. Skipped
// when mpirun is not installed or slvs was built without MPI.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <slvs/parallel/point_runner.hpp>

#include "cli_fixture.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using namespace slvs::testing;
const std::string& kDefaultScenario = default_scenario_path();

std::size_t occurrences(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

const std::string kMpirun = "mpirun --allow-run-as-root --oversubscribe --bind-to none -np 2 ";

class MpiTest : public CliFixture {
 protected:
  void SetUp() override {
    if (std::system("command -v mpirun >/dev/null 2>&1") != 0)
      GTEST_SKIP() << "mpirun is not installed (apt-get install openmpi-bin)";
    if (!slvs::mpi_compiled()) GTEST_SKIP() << "slvs was built without MPI (libopenmpi-dev)";
    CliFixture::SetUp();
  }

  // `prefix slvs args` in dir_ (prefix: "" or kMpirun), one OpenMP thread per process.
  RunResult run(const std::string& prefix, const std::string& args) const {
    return slvs(args, "OMP_NUM_THREADS=1 " + prefix);
  }
};

const std::string kScenarioArg = "--scenario " + sh_quote(kDefaultScenario);

TEST_F(MpiTest, SweepTwoRanksMatchOneProcess) {
  const std::string args = "sweep " + kScenarioArg +
                           " --param controller.gain=0.5:2:8 --param errors.u0_offset=-5:5:3"
                           " --no-plot";
  const RunResult one = run("", args + " --threads 2 --quiet --out S1");
  ASSERT_EQ(one.exit_code, 0) << one.err;
  const RunResult two = run(kMpirun, args + " --threads 1 --out S2");
  ASSERT_EQ(two.exit_code, 0) << two.out << two.err;
  const std::string csv = read_text(dir_ / "S1" / "sweep.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 25);
  EXPECT_EQ(csv, read_text(dir_ / "S2" / "sweep.csv"));
  const json summary = read_json("S2/summary.json");
  EXPECT_EQ(summary["timing"]["processes"], 2);
  EXPECT_EQ(summary["timing"]["computed"], 24);
  // Only rank 0 reports: one summary on stdout, one final progress line on stderr.
  EXPECT_EQ(occurrences(two.out, "sweep 'default': 24 points"), 1u) << two.out;
  EXPECT_EQ(occurrences(two.err, "sweep: 24 points in"), 1u) << two.err;
  EXPECT_NE(two.err.find("1 thread x 2 processes"), std::string::npos) << two.err;
  EXPECT_FALSE(fs::exists(dir_ / "S2.partial"));
}

TEST_F(MpiTest, MonteCarloTwoRanksMatchOneProcess) {
  const std::string args =
      "sweep " + kScenarioArg +
      " --param controller.gain=0.5:2 --param 'errors.sensor_rotation_deg[0]=-0.3:0.3'"
      " --samples 11 --seed 5 --no-plot --quiet";
  ASSERT_EQ(run("", args + " --out M1").exit_code, 0);
  const RunResult two = run(kMpirun, args + " --out M2");
  ASSERT_EQ(two.exit_code, 0) << two.err;
  EXPECT_EQ(read_text(dir_ / "M1" / "sweep.csv"), read_text(dir_ / "M2" / "sweep.csv"));
}

TEST_F(MpiTest, BasinTwoRanksMatchOneProcess) {
  const std::string args =
      "basin " + kScenarioArg + " --grid tilt_x=-70:70:6 --grid tilt_y=-70:70:5 --no-plot --quiet";
  ASSERT_EQ(run("", args + " --threads 2 --out B1").exit_code, 0);
  const RunResult two = run(kMpirun, args + " --threads 1 --out B2");
  ASSERT_EQ(two.exit_code, 0) << two.err;
  const std::string csv = read_text(dir_ / "B1" / "basin.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 31);
  EXPECT_EQ(csv, read_text(dir_ / "B2" / "basin.csv"));
  EXPECT_EQ(occurrences(two.out, "basin 'default'"), 1u) << two.out;
}

TEST_F(MpiTest, InputErrorReportedOnce) {
  const RunResult r =
      run(kMpirun, "sweep " + kScenarioArg + " --param controller.gain=2:1:3 --out E");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(occurrences(r.err, "slvs: error: --param 'controller.gain=2:1:3': LO > HI"), 1u)
      << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "E"));
  EXPECT_FALSE(fs::exists(dir_ / "E.partial"));
}

// A refused --out (checked by rank 0 only) stops every rank: one error line, no rank left
// waiting (`timeout` only turns such a hang into a failure instead of a stuck test).
TEST_F(MpiTest, OutputRefusalStopsEveryRank) {
  fs::create_directory(dir_ / "mine");
  write_text(dir_ / "mine" / "notes.txt", "mine");
  for (const std::string& command : {"sweep " + kScenarioArg + " --param controller.gain=1:2:4",
                                     "basin " + kScenarioArg + " --grid tilt_x=0:10:2"}) {
    const RunResult r = run("timeout 300 " + kMpirun, command + " --no-plot --quiet --out mine");
    EXPECT_NE(r.exit_code, 0) << r.err;
    EXPECT_NE(r.exit_code, 124) << "a rank hung";
    EXPECT_EQ(occurrences(r.err, "slvs: error: output directory 'mine': exists, is not empty"), 1u)
        << r.err;
    EXPECT_EQ(read_text(dir_ / "mine" / "notes.txt"), "mine");
    EXPECT_FALSE(fs::exists(dir_ / "mine.partial"));
  }
}

const std::string kResumeArgs =
    "sweep " + kScenarioArg + " --param controller.gain=0.5:3:80 --threads 1 --no-plot --quiet";

// A single-process sweep that crashes (SIGKILL) right after its 30th journaled point
// (SLVS_FAULT_KILL_AFTER_POINTS), resumed by two ranks: every point once, the same bytes.
TEST_F(MpiTest, ResumeUnderMpiOfAnInterruptedRun) {
  const std::size_t points = 80, crash_after = 30;
  const int status =
      run_slvs(dir_,
               {"sweep", "--scenario", kDefaultScenario, "--param", "controller.gain=0.5:3:80",
                "--threads", "1", "--no-plot", "--quiet", "--out", "K"},
               {{"SLVS_FAULT_KILL_AFTER_POINTS", std::to_string(crash_after)}});
  ASSERT_TRUE(killed_by(status, SIGKILL))
      << "status " << status << ": " << read_text(dir_ / "bg.err");
  ASSERT_EQ(count_lines(dir_ / "K.partial" / "journal.csv"), crash_after);

  const RunResult resumed = run(kMpirun, kResumeArgs + " --resume --out K");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  const json summary = read_json("K/summary.json");
  EXPECT_EQ(summary["timing"]["processes"], 2);
  EXPECT_EQ(summary["timing"]["resumed"].get<std::size_t>(), crash_after);
  EXPECT_EQ(summary["timing"]["computed"].get<std::size_t>(), points - crash_after);
  ASSERT_EQ(run("", kResumeArgs + " --out U").exit_code, 0);
  EXPECT_EQ(read_text(dir_ / "K" / "sweep.csv"), read_text(dir_ / "U" / "sweep.csv"));
  EXPECT_FALSE(fs::exists(dir_ / "K.partial"));
}

// Two ranks whose rank 0 crashes once it has journaled 20 points (whole chunks: at least 20),
// resumed by one process: the same bytes as an uninterrupted run.
TEST_F(MpiTest, ResumeByOneProcessOfAnInterruptedMpiRun) {
  const std::size_t points = 80;
  const RunResult crashed =
      run("SLVS_FAULT_KILL_AFTER_POINTS=20 " + kMpirun, kResumeArgs + " --out K");
  ASSERT_NE(crashed.exit_code, 0) << crashed.err;
  EXPECT_FALSE(fs::exists(dir_ / "K"));
  const std::size_t journaled = count_lines(dir_ / "K.partial" / "journal.csv");
  ASSERT_GE(journaled, 20u);
  ASSERT_LT(journaled, points);

  const RunResult resumed = run("", kResumeArgs + " --resume --out K");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  const json summary = read_json("K/summary.json");
  EXPECT_EQ(summary["timing"]["resumed"].get<std::size_t>(), journaled);
  EXPECT_EQ(summary["timing"]["computed"].get<std::size_t>(), points - journaled);
  ASSERT_EQ(run("", kResumeArgs + " --out U").exit_code, 0);
  EXPECT_EQ(read_text(dir_ / "K" / "sweep.csv"), read_text(dir_ / "U" / "sweep.csv"));
}

}  // namespace
