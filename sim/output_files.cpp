#include <slvs/sim/output_files.hpp>

#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <system_error>

namespace slvs {
namespace fs = std::filesystem;

namespace {

std::string quoted(const fs::path& p) {
  std::string out(1, '\'');
  out += p.string();
  out += '\'';
  return out;
}

fs::path with_suffix(const fs::path& p, const std::string& suffix) {
  fs::path out = p;
  out += suffix;
  return out;
}

std::string pid_suffix(const char* kind) {
  return std::string(".") + kind + "-" + std::to_string(::getpid());
}

[[noreturn]] void fail(const std::string& context, const std::string& what,
                       const std::error_code& ec = {}) {
  throw OutputError(context + ": " + what + (ec ? " (" + ec.message() + ")" : std::string()));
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

}  // namespace

StagedDirectory::StagedDirectory(const fs::path& target) {
  const std::string context = "output directory " + quoted(target);
  if (target.empty()) fail(context, "empty path");
  target_ = normalised(target);
  if (!target_.has_relative_path()) fail(context, "refusing to replace the filesystem root");
  std::error_code ec;
  const fs::file_status status = fs::symlink_status(target_, ec);
  if (fs::exists(status) && !fs::is_directory(status))
    fail(context, "exists and is not a directory");
  if (fs::exists(status)) {
    const fs::path cwd = fs::current_path(ec);
    if (!ec && contains(target_, cwd))
      fail(context, "contains the current directory; refusing to replace it");
  }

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
    staging_ = with_suffix(target_, pid_suffix("tmp"));
    if (fs::exists(fs::symlink_status(staging_, ec))) {
      fs::remove_all(staging_, ec);  // stale, from an interrupted run with the same pid
      if (ec) fail(context, "cannot remove stale " + quoted(staging_), ec);
    }
    if (!fs::create_directory(staging_, ec)) fail(context, "cannot create " + quoted(staging_), ec);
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
  if (!staging_.empty()) fs::remove_all(staging_, ec);
  for (auto it = created_parents_.rbegin(); it != created_parents_.rend(); ++it)
    fs::remove(*it, ec);  // only succeeds while empty
}

void StagedDirectory::commit() {
  const std::string context = "output directory " + quoted(target_);
  if (committed_) fail(context, "already committed");
  std::error_code ec;
  if (fs::exists(fs::symlink_status(target_, ec))) {
    const fs::path old = with_suffix(target_, pid_suffix("old"));
    if (fs::exists(fs::symlink_status(old, ec))) fs::remove_all(old, ec);
    fs::rename(target_, old, ec);
    if (ec) fail(context, "cannot move the existing directory away to " + quoted(old), ec);
    fs::rename(staging_, target_, ec);
    if (ec) {
      std::error_code ignored;
      fs::rename(old, target_, ignored);  // put the old outputs back
      fail(context, "cannot rename " + quoted(staging_) + " into place", ec);
    }
    committed_ = true;
    fs::remove_all(old, ec);  // best effort: the new outputs are in place
  } else {
    fs::rename(staging_, target_, ec);
    if (ec) fail(context, "cannot rename " + quoted(staging_) + " into place", ec);
    committed_ = true;
  }
}

void write_file_atomic(const fs::path& path, std::string_view content) {
  const std::string context = "cannot write " + quoted(path);
  const fs::path tmp = with_suffix(path, pid_suffix("tmp"));
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) fail(context, "cannot create " + quoted(tmp));
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.close();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      fail(context, "write error");
    }
  }
  std::error_code ec;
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

}  // namespace slvs
