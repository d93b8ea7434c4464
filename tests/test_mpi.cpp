// `slvs sweep` and `slvs basin` under mpirun (analysis/point_runner.hpp): two ranks give the same
// CSV, byte for byte, as one process; only rank 0 writes and reports; an interrupted
// single-process run can be resumed under MPI. Skipped when mpirun is not installed or slvs
// was built without MPI.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include <slvs/analysis/point_runner.hpp>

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

std::size_t count_lines(const fs::path& p) {
  const std::string text = read_text(p);
  return std::size_t(std::count(text.begin(), text.end(), '\n'));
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
  const json summary = json::parse(read_text(dir_ / "S2" / "summary.json"));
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

// A single-process sweep killed midway, resumed by two ranks: every point once, the same bytes.
TEST_F(MpiTest, ResumeUnderMpiOfAnInterruptedRun) {
  const std::size_t points = 200;
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (::chdir(dir_.c_str()) != 0) ::_exit(126);
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, STDOUT_FILENO);
    ::dup2(null, STDERR_FILENO);
    ::execl(SLVS_EXECUTABLE, SLVS_EXECUTABLE, "sweep", "--scenario", kDefaultScenario.c_str(),
            "--param", "controller.gain=0.5:3:200", "--threads", "1", "--no-plot", "--quiet",
            "--out", "K", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ASSERT_GT(pid, 0);
  const fs::path journal = dir_ / "K.partial" / "journal.csv";
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < deadline &&
         (!fs::exists(journal) || count_lines(journal) < 30))
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the sweep ended before it could be killed";
  const std::size_t journaled = count_lines(journal);
  ASSERT_GE(journaled, 30u);
  ASSERT_LT(journaled, points);

  const std::string args =
      "sweep " + kScenarioArg + " --param controller.gain=0.5:3:200 --threads 1 --no-plot --quiet";
  const RunResult resumed = run(kMpirun, args + " --resume --out K");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  const json summary = json::parse(read_text(dir_ / "K" / "summary.json"));
  EXPECT_EQ(summary["timing"]["resumed"].get<std::size_t>(), journaled);
  EXPECT_EQ(summary["timing"]["computed"].get<std::size_t>(), points - journaled);
  ASSERT_EQ(run("", args + " --out U").exit_code, 0);
  EXPECT_EQ(read_text(dir_ / "K" / "sweep.csv"), read_text(dir_ / "U" / "sweep.csv"));
  EXPECT_FALSE(fs::exists(dir_ / "K.partial"));
}

}  // namespace
