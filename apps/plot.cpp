#include "plot.hpp"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace slvs::cli {
namespace fs = std::filesystem;

namespace {

// Exit status the child uses when exec itself fails; the message follows a marker on the pipe.
constexpr int kExecFailed = 127;
constexpr const char kExecMarker[] = "slvs-exec-failed: ";

// The script in a private temporary file, removed on scope exit.
class TempScript {
 public:
  TempScript() {
    std::string pattern = (fs::temp_directory_path() / "slvs-plot-XXXXXX.py").string();
    std::vector<char> name(pattern.begin(), pattern.end());
    name.push_back('\0');
    const int fd = ::mkstemps(name.data(), 3);
    if (fd < 0)
      throw CliError(std::string("plot: cannot create a temporary script: ") +
                     std::strerror(errno));
    path_ = name.data();
    const std::string_view text = plot_script();
    std::size_t written = 0;
    while (written < text.size()) {
      const ssize_t n = ::write(fd, text.data() + written, text.size() - written);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        const std::string why = std::strerror(errno);
        ::close(fd);
        throw CliError("plot: cannot write " + path_.string() + ": " + why);
      }
      written += std::size_t(n);
    }
    ::close(fd);
  }
  ~TempScript() {
    std::error_code ec;
    fs::remove(path_, ec);
  }
  TempScript(const TempScript&) = delete;
  TempScript& operator=(const TempScript&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

struct ChildResult {
  int status = 0;      // waitpid status
  std::string output;  // stdout + stderr
};

ChildResult run_child(const std::vector<std::string>& argv) {
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0)
    throw CliError(std::string("plot: cannot create a pipe: ") + std::strerror(errno));
  const pid_t pid = ::fork();
  if (pid < 0) {
    const std::string why = std::strerror(errno);
    ::close(fds[0]);
    ::close(fds[1]);
    throw CliError("plot: cannot fork: " + why);
  }
  if (pid == 0) {
    ::dup2(fds[1], STDOUT_FILENO);
    ::dup2(fds[1], STDERR_FILENO);
    const int devnull = ::open("/dev/null", O_RDONLY);
    if (devnull >= 0) ::dup2(devnull, STDIN_FILENO);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    ::execvp(args[0], args.data());
    const std::string message = std::string(kExecMarker) + std::strerror(errno) + "\n";
    [[maybe_unused]] const ssize_t ignored = ::write(STDERR_FILENO, message.data(), message.size());
    ::_exit(kExecFailed);
  }
  ::close(fds[1]);
  ChildResult result;
  char buffer[4096];
  for (;;) {
    const ssize_t n = ::read(fds[0], buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    result.output.append(buffer, std::size_t(n));
  }
  ::close(fds[0]);
  while (::waitpid(pid, &result.status, 0) < 0) {
    if (errno != EINTR) throw CliError(std::string("plot: waitpid: ") + std::strerror(errno));
  }
  return result;
}

std::string last_line(const std::string& text) {
  std::string_view v(text);
  while (!v.empty() && (v.back() == '\n' || v.back() == '\r' || v.back() == ' '))
    v.remove_suffix(1);
  const auto nl = v.find_last_of('\n');
  return std::string(nl == std::string_view::npos ? v : v.substr(nl + 1));
}

}  // namespace

std::string plot_interpreter() {
  const char* env = std::getenv("SLVS_PYTHON");
  return env != nullptr && *env != '\0' ? std::string(env) : std::string("/usr/bin/python3");
}

void plot_trajectory(const fs::path& csv, const fs::path& png, const std::string& title) {
  const std::string python = plot_interpreter();
  const TempScript script;
  std::error_code ec;
  fs::remove(png, ec);
  const ChildResult r =
      run_child({python, script.path().string(), csv.string(), png.string(), title});
  const std::string line = last_line(r.output);
  if (WIFSIGNALED(r.status))
    throw CliError("plot: " + python + " was killed by signal " +
                   std::to_string(WTERMSIG(r.status)));
  const int code = WIFEXITED(r.status) ? WEXITSTATUS(r.status) : -1;
  if (code == kExecFailed && line.rfind(kExecMarker, 0) == 0)
    throw CliError("plot: cannot run " + python + ": " + line.substr(std::strlen(kExecMarker)) +
                   " (set SLVS_PYTHON to a Python 3 interpreter with matplotlib)");
  if (code == 3)
    throw CliError("plot: " + python +
                   " cannot import matplotlib; apt-get install python3-matplotlib (or set "
                   "SLVS_PYTHON to a Python with matplotlib)");
  if (code != 0)
    throw CliError("plot: " + python + " failed (exit status " + std::to_string(code) + ")" +
                   (line.empty() ? std::string() : ": " + line));
  if (!fs::is_regular_file(png, ec) || fs::file_size(png, ec) == 0)
    throw CliError("plot: " + python + " wrote no image to " + png.string());
}

}  // namespace slvs::cli
