#include <slvs/io/output_files.hpp>

#include <fcntl.h>
#include <stdio.h>  // renameat2 (glibc >= 2.28)
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <system_error>

namespace slvs::inline io {
namespace fs = std::filesystem;

namespace {

constexpr std::string_view kMarkerHeader =
    "# slvs output directory: slvs wrote every entry listed below and replaces the directory "
    "as a whole";

std::string quoted(const fs::path& p) {
  std::string out(1, '\'');
  out += p.string();
  out += '\'';
  return out;
}

[[noreturn]] void fail(const std::string& context, const std::string& what,
                       const std::error_code& ec = {}) {
  throw OutputError(context + ": " + what + (ec ? " (" + ec.message() + ")" : std::string()));
}

std::error_code errno_code() {
  return {errno, std::generic_category()};
}

// Absolute, normalised, without a trailing separator.
fs::path normalised(const fs::path& p) {
  fs::path out = fs::absolute(p).lexically_normal();
  if (!out.has_filename() && out.has_relative_path()) out = out.parent_path();
  return out;
}

// True when `inner` is `outer` or lies below it (symlinks resolved as far as they exist).
bool contains(const fs::path& outer, const fs::path& inner) {
  std::error_code ec;
  fs::path a = fs::weakly_canonical(outer, ec);
  if (ec) a = outer;
  fs::path b = fs::weakly_canonical(inner, ec);
  if (ec) b = inner;
  auto ia = a.begin(), ib = b.begin();
  for (; ia != a.end(); ++ia, ++ib) {
    if (ia->empty()) continue;  // trailing separator
    if (ib == b.end() || *ia != *ib) return false;
  }
  return true;
}

// base + ".<kind>-<pid>-<n>" for the next n of this process.
fs::path numbered_sibling(const fs::path& base, const char* kind) {
  static std::atomic<unsigned long> counter{0};
  fs::path p = base;
  p += std::string(".") + kind + "-" + std::to_string(::getpid()) + "-" +
       std::to_string(counter.fetch_add(1));
  return p;
}

// A fresh directory base.<kind>-<pid>-<n> made by this call (mkdir, never an existing path).
fs::path create_fresh_directory(const fs::path& base, const char* kind,
                                const std::string& context) {
  for (int attempt = 0; attempt < 1000; ++attempt) {
    const fs::path p = numbered_sibling(base, kind);
    if (::mkdir(p.c_str(), 0777) == 0) return p;
    if (errno != EEXIST) fail(context, "cannot create " + quoted(p), errno_code());
  }
  fail(context, "cannot find a free temporary name beside " + quoted(base));
}

// A fresh regular file base.tmp-<pid>-<n> made by this call (O_EXCL), open for writing.
int create_fresh_file(const fs::path& base, fs::path& path, const std::string& context) {
  for (int attempt = 0; attempt < 1000; ++attempt) {
    path = numbered_sibling(base, "tmp");
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd >= 0) return fd;
    if (errno != EEXIST) fail(context, "cannot create " + quoted(path), errno_code());
  }
  fail(context, "cannot find a free temporary name beside " + quoted(base));
}

// Every entry below dir (symbolic links not followed), relative, '/'-separated, directories
// with a trailing '/', sorted.
std::vector<std::string> directory_entries(const fs::path& dir, std::error_code& ec) {
  std::vector<std::string> out;
  fs::recursive_directory_iterator it(dir, ec), end;
  for (; !ec && it != end; it.increment(ec)) {
    std::string relative = it->path().lexically_relative(dir).generic_string();
    std::error_code type_ec;
    if (fs::is_directory(it->symlink_status(type_ec))) relative += '/';
    out.push_back(std::move(relative));
  }
  std::sort(out.begin(), out.end());
  return out;
}

// Renames from onto to. exchange: both exist and swap; otherwise `to` must not exist. Returns
// false with errno = EINVAL when the filesystem (or kernel) does not support the flag.
bool rename_with_flag(const fs::path& from, const fs::path& to, bool exchange) {
  return ::renameat2(AT_FDCWD, from.c_str(), AT_FDCWD, to.c_str(),
                     exchange ? RENAME_EXCHANGE : RENAME_NOREPLACE) == 0;
}

bool unsupported(int error) {
  return error == EINVAL || error == ENOSYS || error == EOPNOTSUPP;
}

// Deletes a replaced output directory: the entries its marker lists (deepest first), the
// marker, then the directory if that left it empty. Anything else stays.
void remove_replaced_directory(const fs::path& dir) {
  std::error_code ec;
  if (const std::optional<OutputMarker> marker = read_output_marker(dir)) {
    for (auto it = marker->entries.rbegin(); it != marker->entries.rend(); ++it) {
      std::string entry = *it;
      if (!entry.empty() && entry.back() == '/') entry.pop_back();
      if (!entry.empty()) fs::remove(dir / entry, ec);  // a directory only once empty
    }
    fs::remove(dir / kOutputMarkerName, ec);
  }
  fs::remove(dir, ec);
}

}  // namespace

// ----------------------------------------------------------------------------- ownership

std::string output_marker_text(const OutputMarker& marker) {
  std::string text(kMarkerHeader);
  text += '\n';
  if (!marker.command.empty()) text += "command=" + marker.command + "\n";
  for (const std::string& entry : marker.entries) text += "entry=" + entry + "\n";
  return text;
}

std::optional<OutputMarker> read_output_marker(const fs::path& dir) {
  const fs::path path = dir / kOutputMarkerName;
  std::error_code ec;
  if (!fs::is_regular_file(fs::symlink_status(path, ec))) return std::nullopt;
  std::ifstream in(path, std::ios::binary);
  std::string line;
  if (!in || !std::getline(in, line) || line != kMarkerHeader) return std::nullopt;
  OutputMarker marker;
  while (std::getline(in, line)) {
    if (line.rfind("command=", 0) == 0)
      marker.command = line.substr(8);
    else if (line.rfind("entry=", 0) == 0)
      marker.entries.insert(line.substr(6));
  }
  if (in.bad()) return std::nullopt;
  return marker;
}

std::string output_directory_refusal(const fs::path& dir) {
  std::error_code ec;
  const fs::file_status status = fs::symlink_status(dir, ec);
  if (status.type() == fs::file_type::none) return "cannot be examined (" + ec.message() + ")";
  if (!fs::exists(status)) return "";
  if (fs::is_symlink(status))
    return "is a symbolic link; slvs replaces only a directory it wrote (give the real directory "
           "or another path)";
  if (!fs::is_directory(status)) return "exists and is not a directory";
  const std::vector<std::string> entries = directory_entries(dir, ec);
  if (ec) return "cannot be read (" + ec.message() + ")";
  if (entries.empty()) return "";
  const std::optional<OutputMarker> marker = read_output_marker(dir);
  if (!marker)
    return "exists, is not empty and is not an slvs output directory (no " +
           std::string(kOutputMarkerName) +
           "); slvs does not delete what it did not write: move it away or choose another "
           "output directory";
  for (const std::string& entry : entries)
    if (entry != kOutputMarkerName && !marker->entries.count(entry))
      return "holds '" + entry +
             "', which slvs did not write; move it away or choose another output directory";
  return "";
}

std::string output_file_refusal(const fs::path& dir, const std::string& name) {
  std::error_code ec;
  if (!fs::is_directory(fs::status(dir, ec))) return "the directory does not exist";
  const fs::file_status status = fs::symlink_status(dir / name, ec);
  if (status.type() == fs::file_type::none) return "cannot be examined (" + ec.message() + ")";
  if (!fs::exists(status)) return "";
  if (fs::is_symlink(status)) return "is a symbolic link; slvs replaces only a file it wrote";
  if (!fs::is_regular_file(status)) return "exists and is not a regular file";
  const std::optional<OutputMarker> marker = read_output_marker(dir);
  if (marker && marker->entries.count(name)) return "";
  return std::string("exists and slvs did not write it (") + (marker ? "not listed in " : "no ") +
         std::string(kOutputMarkerName) + " in its directory); move it away first";
}

void install_output_file(const fs::path& dir, const std::string& name, const fs::path& file) {
  const fs::path target = dir / name;
  const std::string context = "cannot write " + quoted(target);
  const std::string refusal = output_file_refusal(dir, name);
  if (!refusal.empty()) fail(context, refusal);
  std::optional<OutputMarker> marker = read_output_marker(dir);
  std::error_code ec;
  if (marker && marker->entries.count(name)) {
    fs::rename(file, target, ec);  // a file slvs wrote
    if (ec) fail(context, "cannot rename " + quoted(file), ec);
  } else if (!rename_with_flag(file, target, false)) {
    if (errno == EEXIST) fail(context, "it appeared meanwhile; left untouched");
    if (!unsupported(errno)) fail(context, "cannot rename " + quoted(file), errno_code());
    // No RENAME_NOREPLACE here: link(2) does not replace either.
    if (::link(file.c_str(), target.c_str()) != 0) {
      if (errno == EEXIST) fail(context, "it appeared meanwhile; left untouched");
      fail(context, "cannot link " + quoted(file), errno_code());
    }
    fs::remove(file, ec);
  }
  if (marker && !marker->entries.count(name)) {
    marker->entries.insert(name);
    write_file_atomic(dir / kOutputMarkerName, output_marker_text(*marker));
  }
}

fs::path create_temporary_directory(const fs::path& base) {
  return create_fresh_directory(base, "tmp", "cannot create a directory beside " + quoted(base));
}

fs::path create_temporary_file(const fs::path& base) {
  fs::path path;
  const int fd = create_fresh_file(base, path, "cannot write " + quoted(base));
  ::close(fd);
  return path;
}

// ----------------------------------------------------------------------------- StagedDirectory

StagedDirectory::StagedDirectory(const fs::path& target, std::string command)
    : command_(std::move(command)) {
  const std::string context = "output directory " + quoted(target);
  if (target.empty()) fail(context, "empty path");
  target_ = normalised(target);
  if (!target_.has_relative_path()) fail(context, "refusing to replace the filesystem root");
  std::error_code ec;
  if (fs::is_directory(fs::symlink_status(target_, ec))) {
    const fs::path cwd = fs::current_path(ec);
    if (!ec && contains(target_, cwd))
      fail(context, "contains the current directory; refusing to replace it");
  }
  if (const std::string refusal = output_directory_refusal(target_); !refusal.empty())
    fail(context, refusal);

  // Missing parents, outermost first.
  std::vector<fs::path> missing;
  for (fs::path p = target_.parent_path(); !p.empty(); p = p.parent_path()) {
    const fs::file_status s = fs::status(p, ec);
    if (fs::exists(s)) {
      if (!fs::is_directory(s)) fail(context, quoted(p) + " is not a directory");
      break;
    }
    missing.push_back(p);
    if (p == p.parent_path()) break;
  }
  std::reverse(missing.begin(), missing.end());
  try {
    for (const fs::path& p : missing) {
      if (!fs::create_directory(p, ec) && ec) fail(context, "cannot create " + quoted(p), ec);
      created_parents_.push_back(p);
    }
    staging_ = create_fresh_directory(target_, "tmp", context);
  } catch (...) {
    staging_.clear();
    for (auto it = created_parents_.rbegin(); it != created_parents_.rend(); ++it)
      fs::remove(*it, ec);
    throw;
  }
}

StagedDirectory::~StagedDirectory() {
  if (committed_) return;
  std::error_code ec;
  if (!staging_.empty()) fs::remove_all(staging_, ec);  // made by this object
  for (auto it = created_parents_.rbegin(); it != created_parents_.rend(); ++it)
    fs::remove(*it, ec);  // only succeeds while empty
}

void StagedDirectory::commit() {
  const std::string context = "output directory " + quoted(target_);
  if (committed_) fail(context, "already committed");
  std::error_code ec;
  OutputMarker marker{command_, {}};
  for (const std::string& entry : directory_entries(staging_, ec))
    if (entry != kOutputMarkerName) marker.entries.insert(entry);
  if (ec) fail(context, "cannot list " + quoted(staging_), ec);
  write_file_atomic(staging_ / kOutputMarkerName, output_marker_text(marker));

  // Checked again: the target may have changed while the run was computing.
  if (const std::string refusal = output_directory_refusal(target_); !refusal.empty())
    fail(context, refusal);
  if (!fs::exists(fs::symlink_status(target_, ec))) {
    if (rename_with_flag(staging_, target_, false)) {
      committed_ = true;
      return;
    }
    if (errno == EEXIST) fail(context, "appeared while the run was writing; left untouched");
    if (!unsupported(errno))
      fail(context, "cannot rename " + quoted(staging_) + " into place", errno_code());
    fs::rename(staging_, target_, ec);  // replaces at most an empty directory
    if (ec) fail(context, "cannot rename " + quoted(staging_) + " into place", ec);
    committed_ = true;
    return;
  }
  if (rename_with_flag(staging_, target_, true)) {
    committed_ = true;
    remove_replaced_directory(staging_);  // staging_ now holds the old directory
    return;
  }
  if (!unsupported(errno))
    fail(context, "cannot swap " + quoted(staging_) + " into place", errno_code());
  // Without RENAME_EXCHANGE: the old directory onto a fresh empty one, then the new one in.
  const fs::path old = create_fresh_directory(target_, "old", context);
  fs::rename(target_, old, ec);
  if (ec) {
    fs::remove(old, ec);
    fail(context, "cannot move the existing directory away", ec);
  }
  fs::rename(staging_, target_, ec);
  if (ec) {
    std::error_code ignored;
    fs::rename(old, target_, ignored);  // put the old outputs back
    fail(context, "cannot rename " + quoted(staging_) + " into place", ec);
  }
  committed_ = true;
  remove_replaced_directory(old);
}

// ----------------------------------------------------------------------------- files

void write_file_atomic(const fs::path& path, std::string_view content) {
  const std::string context = "cannot write " + quoted(path);
  fs::path tmp;
  const int fd = create_fresh_file(path, tmp, context);
  std::size_t written = 0;
  int error = 0;
  while (written < content.size()) {
    const ssize_t n = ::write(fd, content.data() + written, content.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      error = n < 0 ? errno : EIO;
      break;
    }
    written += std::size_t(n);
  }
  if (::close(fd) != 0 && error == 0) error = errno;
  std::error_code ec;
  if (error != 0) {
    fs::remove(tmp, ec);
    fail(context, "write error", {error, std::generic_category()});
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    fail(context, "cannot rename " + quoted(tmp), ec);
  }
}

std::string read_text_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail("cannot read " + quoted(path), "cannot open");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) fail("cannot read " + quoted(path), "read error");
  return text.str();
}

}  // namespace slvs::inline io
