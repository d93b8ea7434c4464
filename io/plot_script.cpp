#include <slvs/io/plot_script.hpp>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <slvs/io/output_files.hpp>

namespace slvs::inline io {
namespace fs = std::filesystem;

namespace {

constexpr int kExecFailed = 127;
constexpr const char kExecMarker[] = "slvs-exec-failed: ";

std::string last_line(const std::string& text) {
  std::string_view v(text);
  while (!v.empty() && (v.back() == '\n' || v.back() == '\r' || v.back() == ' '))
    v.remove_suffix(1);
  const auto nl = v.find_last_of('\n');
  return std::string(nl == std::string_view::npos ? v : v.substr(nl + 1));
}

// The script in a private temporary file, removed on scope exit.
class TempScript {
 public:
  explicit TempScript(std::string_view text) {
    std::string pattern = (fs::temp_directory_path() / "slvs-plot-XXXXXX.py").string();
    std::vector<char> name(pattern.begin(), pattern.end());
    name.push_back('\0');
    const int fd = ::mkstemps(name.data(), 3);
    if (fd < 0)
      throw OutputError(std::string("plot: cannot create a temporary script: ") +
                        std::strerror(errno));
    path_ = name.data();
    std::size_t written = 0;
    while (written < text.size()) {
      const ssize_t n = ::write(fd, text.data() + written, text.size() - written);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        const std::string why = std::strerror(errno);
        ::close(fd);
        throw OutputError("plot: cannot write " + path_.string() + ": " + why);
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

}  // namespace

void run_plot_script(const std::string& interpreter, std::string_view script,
                     const std::vector<std::string>& args, const fs::path& png) {
  const TempScript file(script);
  std::error_code ec;
  fs::remove(png, ec);
  std::vector<std::string> argv{interpreter, file.path().string()};
  argv.insert(argv.end(), args.begin(), args.end());

  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0)
    throw OutputError(std::string("plot: cannot create a pipe: ") + std::strerror(errno));
  const pid_t pid = ::fork();
  if (pid < 0) {
    const std::string why = std::strerror(errno);
    ::close(fds[0]);
    ::close(fds[1]);
    throw OutputError("plot: cannot fork: " + why);
  }
  if (pid == 0) {
    ::dup2(fds[1], STDOUT_FILENO);
    ::dup2(fds[1], STDERR_FILENO);
    const int devnull = ::open("/dev/null", O_RDONLY);
    if (devnull >= 0) ::dup2(devnull, STDIN_FILENO);
    std::vector<char*> c_args;
    for (const auto& a : argv) c_args.push_back(const_cast<char*>(a.c_str()));
    c_args.push_back(nullptr);
    ::execvp(c_args[0], c_args.data());
    const std::string message = std::string(kExecMarker) + std::strerror(errno) + "\n";
    [[maybe_unused]] const ssize_t ignored = ::write(STDERR_FILENO, message.data(), message.size());
    ::_exit(kExecFailed);
  }
  ::close(fds[1]);
  std::string output;
  char buffer[4096];
  for (;;) {
    const ssize_t n = ::read(fds[0], buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    output.append(buffer, std::size_t(n));
  }
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw OutputError(std::string("plot: waitpid: ") + std::strerror(errno));
  }
  const std::string line = last_line(output);
  if (WIFSIGNALED(status))
    throw OutputError("plot: " + interpreter + " was killed by signal " +
                      std::to_string(WTERMSIG(status)));
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (code == kExecFailed && line.rfind(kExecMarker, 0) == 0)
    throw OutputError("plot: cannot run " + interpreter + ": " +
                      line.substr(std::strlen(kExecMarker)) +
                      " (set SLVS_PYTHON to a Python 3 interpreter with matplotlib)");
  if (code == 3)
    throw OutputError("plot: " + interpreter +
                      " cannot import matplotlib; apt-get install python3-matplotlib (or set "
                      "SLVS_PYTHON to a Python with matplotlib)");
  if (code != 0)
    throw OutputError("plot: " + interpreter + " failed (exit status " + std::to_string(code) +
                      ")" + (line.empty() ? std::string() : ": " + line));
  if (!fs::is_regular_file(png, ec) || fs::file_size(png, ec) == 0)
    throw OutputError("plot: " + interpreter + " wrote no image to " + png.string());
}

}  // namespace slvs::inline io
