// Output files that appear complete or not at all.
//
// StagedDirectory: every output of a run is written into a fresh temporary sibling of the target
// directory (DIR.tmp-<pid>); commit() moves it onto DIR (an existing DIR is replaced: renamed away
// to DIR.old-<pid>, the new one renamed in, the old one deleted). Without commit() (an exception,
// a failed plot...), the destructor removes the temporary directory and any parent directories it
// created, so a failed run leaves nothing behind and an existing DIR untouched.
//
// write_file_atomic: content into path.tmp-<pid>, then renamed onto path.
//
// Failures throw OutputError, whose message is one line naming the path.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace slvs {

class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class StagedDirectory {
 public:
  // Creates the temporary directory (and the missing parents of target). Refuses a target that
  // is not a directory, is the filesystem root, or contains the current working directory.
  explicit StagedDirectory(const std::filesystem::path& target);
  ~StagedDirectory();
  StagedDirectory(const StagedDirectory&) = delete;
  StagedDirectory& operator=(const StagedDirectory&) = delete;

  // Where to write the outputs until commit().
  const std::filesystem::path& path() const { return staging_; }
  // The final directory (absolute, normalised).
  const std::filesystem::path& target() const { return target_; }
  // path() / name.
  std::filesystem::path file(std::string_view name) const { return staging_ / name; }

  // Moves the staged directory onto target(). Once only.
  void commit();
  bool committed() const { return committed_; }

 private:
  std::filesystem::path target_;
  std::filesystem::path staging_;
  std::vector<std::filesystem::path> created_parents_;  // innermost last
  bool committed_ = false;
};

// Writes content to path through a temporary file in the same directory and a rename.
void write_file_atomic(const std::filesystem::path& path, std::string_view content);

// Reads a whole file; throws OutputError.
std::string read_text_file(const std::filesystem::path& path);

}  // namespace slvs
