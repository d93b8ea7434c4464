// The journal of a point run (journal.hpp): manifest, checksummed rows, lock, resumption.
#include <slvs/parallel/journal.hpp>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <fstream>

#include <slvs/io/output_files.hpp>
#include <slvs/parallel/analysis_error.hpp>

namespace slvs::inline parallel {
namespace fs = std::filesystem;

namespace {

std::string errno_text() {
  return std::strerror(errno);
}

std::string quoted(const fs::path& p) {
  return "'" + p.string() + "'";
}

std::uint64_t fnv1a64(std::string_view text) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const unsigned char c : text) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

std::string checksum_hex(std::string_view text) {
  char buffer[17];
  std::snprintf(buffer, sizeof buffer, "%016llx", static_cast<unsigned long long>(fnv1a64(text)));
  return buffer;
}

std::string escape_manifest(std::string_view v) {
  std::string out;
  for (const char c : v) {
    if (c == '\\')
      out += "\\\\";
    else if (c == '\n')
      out += "\\n";
    else
      out += c;
  }
  return out;
}

constexpr std::string_view kManifestHeader =
    "# slvs point-run manifest: the arguments of the interrupted run";

std::string manifest_text(const std::vector<std::pair<std::string, std::string>>& manifest) {
  std::string text(kManifestHeader);
  text += '\n';
  for (const auto& [key, value] : manifest) text += key + "=" + escape_manifest(value) + "\n";
  return text;
}

void write_all(int fd, std::string_view text, const fs::path& path) {
  std::size_t written = 0;
  while (written < text.size()) {
    const ssize_t n = ::write(fd, text.data() + written, text.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0)
      throw OutputError("journal " + quoted(path) + ": cannot write (" + errno_text() + ")");
    written += std::size_t(n);
  }
}

}  // namespace

std::string journal_line(std::string_view row) {
  std::string line(row);
  line += '\t';
  line += checksum_hex(row);
  line += '\n';
  return line;
}

bool row_index(std::string_view row, std::size_t& index) {
  const auto comma = row.find(',');
  if (comma == 0 || comma == std::string_view::npos) return false;
  const auto [end, ec] = std::from_chars(row.data(), row.data() + comma, index);
  return ec == std::errc() && end == row.data() + comma;
}

bool is_journal_directory(const fs::path& dir) {
  std::error_code ec;
  const fs::path manifest = dir / "manifest.txt";
  if (!fs::is_regular_file(fs::symlink_status(manifest, ec))) return false;
  std::ifstream in(manifest, std::ios::binary);
  std::string line;
  return std::getline(in, line) && line == kManifestHeader;
}

Journal::Journal(const fs::path& dir, bool resume, const Manifest& manifest, std::size_t count,
                 std::vector<std::string>& rows, std::vector<char>& have, std::size_t& loaded)
    : dir_(dir) {
  const std::string context = "journal directory " + quoted(dir_);
  std::error_code ec;
  const fs::file_status status = fs::symlink_status(dir_, ec);
  if (fs::is_symlink(status))
    throw AnalysisError(context +
                        " is a symbolic link; slvs uses only a journal directory it made: "
                        "move it away or choose another --out");
  if (fs::exists(status) && !fs::is_directory(status))
    throw AnalysisError(context + " exists and is not a directory");
  const bool existed = fs::is_directory(status) && !fs::is_empty(dir_, ec);
  if (existed) {
    if (!is_journal_directory(dir_))
      throw AnalysisError(context +
                          " exists and is not an slvs journal (no slvs manifest.txt); slvs "
                          "does not delete what it did not write: move it away or choose "
                          "another --out");
    lock(dir_);
    if (!resume)
      throw AnalysisError(context +
                          " holds an interrupted run: rerun with --resume (and the same "
                          "arguments) to continue it, or delete it");
    check_manifest(read_text_file(dir_ / "manifest.txt"), manifest);
    loaded = load(count, rows, have);
  } else {
    create(manifest);
  }
  fd_ = ::open(journal_path().c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0)
    throw OutputError("journal " + quoted(journal_path()) + ": cannot open (" + errno_text() + ")");
}

Journal::~Journal() {
  if (fd_ >= 0) ::close(fd_);
  if (lock_fd_ >= 0) ::close(lock_fd_);
}

void Journal::append(std::string_view lines) {
  if (!lines.empty()) write_all(fd_, lines, journal_path());
}

fs::path Journal::journal_path() const {
  return dir_ / "journal.csv";
}

void Journal::lock(const fs::path& dir) {
  const fs::path path = dir / "lock";
  lock_fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (lock_fd_ < 0)
    throw OutputError("journal lock " + quoted(path) + ": cannot open (" + errno_text() + ")");
  if (::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
    if (errno == EWOULDBLOCK)
      throw AnalysisError("journal directory " + quoted(dir_) +
                          " is in use by another running process");
    throw OutputError("journal lock " + quoted(path) + ": " + errno_text());
  }
}

void Journal::create(const Manifest& manifest) {
  const std::string context = "journal directory " + quoted(dir_);
  std::error_code ec;
  fs::create_directories(dir_.parent_path(), ec);
  if (ec) throw OutputError(context + ": cannot create its parent (" + ec.message() + ")");
  const fs::path staging = create_temporary_directory(dir_);
  try {
    write_file_atomic(staging / "manifest.txt", manifest_text(manifest));
    write_file_atomic(staging / "journal.csv", "");
    lock(staging);
    fs::rename(staging, dir_, ec);  // replaces at most an empty directory
    if (ec)
      throw AnalysisError(context +
                          " appeared while this run was starting (another run?): " + ec.message());
  } catch (...) {
    if (lock_fd_ >= 0) ::close(lock_fd_);
    lock_fd_ = -1;
    fs::remove_all(staging, ec);  // made above
    throw;
  }
}

void Journal::check_manifest(const std::string& text, const Manifest& expected) {
  std::vector<std::pair<std::string, std::string>> found;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    const std::string line = text.substr(start, end - start);
    start = end + 1;
    if (line.empty() || line[0] == '#') continue;
    const auto eq = line.find('=');
    if (eq == std::string::npos) continue;
    found.emplace_back(line.substr(0, eq), line.substr(eq + 1));
  }
  const std::string context = "--resume: the interrupted run in " + quoted(dir_);
  for (std::size_t i = 0; i < std::max(found.size(), expected.size()); ++i) {
    if (i >= found.size())
      throw AnalysisError(context + " has no '" + expected[i].first + "' (not the same command?)");
    if (i >= expected.size() || found[i].first != expected[i].first)
      throw AnalysisError(context + " was started by a different command ('" + found[i].first +
                          "' where '" + (i < expected.size() ? expected[i].first : "") +
                          "' was expected)");
    if (found[i].second != escape_manifest(expected[i].second))
      throw AnalysisError(context + " used a different " + expected[i].first +
                          "; give the same arguments, or delete " + quoted(dir_) +
                          " to start afresh");
  }
}

std::size_t Journal::load(std::size_t count, std::vector<std::string>& rows,
                          std::vector<char>& have) {
  std::string text;
  std::error_code ec;
  if (fs::exists(journal_path(), ec)) text = read_text_file(journal_path());
  std::string kept;
  std::size_t loaded = 0;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    if (end == std::string::npos) break;  // no final newline: an interrupted write
    const std::string_view line(text.data() + start, end - start);
    start = end + 1;
    const auto tab = line.rfind('\t');
    if (tab == std::string_view::npos) continue;
    const std::string_view row = line.substr(0, tab);
    if (line.substr(tab + 1) != checksum_hex(row)) continue;
    std::size_t index = 0;
    if (!row_index(row, index) || index >= count || have[index]) continue;
    rows[index] = std::string(row);
    have[index] = 1;
    kept += journal_line(row);
    ++loaded;
  }
  if (kept.size() != text.size()) write_file_atomic(journal_path(), kept);
  return loaded;
}

fs::path journal_directory_for(const fs::path& out) {
  fs::path p = fs::absolute(out).lexically_normal();
  if (!p.has_filename() && p.has_relative_path()) p = p.parent_path();
  p += ".partial";
  return p;
}

void remove_journal(const fs::path& journal_dir) {
  if (!is_journal_directory(journal_dir)) return;  // not a journal slvs made
  std::error_code ec;
  const std::vector<std::string> names{"journal.csv", "lock"};
  for (const std::string& name : names) fs::remove(journal_dir / name, ec);
  // Temporary files of an interrupted write_file_atomic: <name>.tmp-<pid>-<n>.
  std::vector<fs::path> leftovers;
  for (fs::directory_iterator it(journal_dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    for (const char* prefix : {"journal.csv.tmp-", "manifest.txt.tmp-"})
      if (name.rfind(prefix, 0) == 0 && it->is_regular_file()) leftovers.push_back(it->path());
  }
  for (const fs::path& p : leftovers) fs::remove(p, ec);
  fs::remove(journal_dir / "manifest.txt", ec);
  fs::remove(journal_dir, ec);  // only once empty: anything else stays
}

}  // namespace slvs::inline parallel
