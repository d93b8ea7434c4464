// Output files that appear complete or not at all, and never at the expense of a file slvs did
// not write.
//
// Ownership rule: slvs replaces or deletes only what it wrote. Every output directory it creates
// holds a marker file, .slvs-output, listing the command and every entry slvs put there
// (output_marker_text). An existing path may be replaced as an output directory only when it is
// absent, an empty directory, or an slvs output directory holding nothing but what its marker
// lists. Anything else (a user's directory, a file, a symbolic link, an output directory to which
// the user added a file) is refused with a one-line reason (output_directory_refusal).
//
// StagedDirectory: every output of a run is written into a fresh temporary sibling of the target
// directory (DIR.tmp-<pid>-<n>, created exclusively: never an existing path). commit() writes the
// marker, checks the target again and swaps the staged directory into place (renameat2
// RENAME_EXCHANGE; without it, the old directory is renamed onto a fresh empty DIR.old-<pid>-<n>
// first); then only the entries the old marker lists are deleted. Without commit() (an
// exception, a failed plot...), the destructor removes the temporary directory and any parent
// directories it created, so a failed run leaves nothing behind and an existing DIR untouched.
//
// write_file_atomic: content into a fresh path.tmp-<pid>-<n> (created exclusively), then renamed
// onto path. The caller makes sure that path may be replaced.
//
// Failures throw OutputError, whose message is one line naming the path.
#pragma once

#include <filesystem>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace slvs::inline io {

class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The marker file of an slvs output directory.
inline constexpr std::string_view kOutputMarkerName = ".slvs-output";

// What a marker says: the command that wrote the directory and every entry it put there,
// relative to the directory, '/'-separated, directories with a trailing '/'.
struct OutputMarker {
  std::string command;
  std::set<std::string> entries;
};

// The marker's text: the first line "# slvs output directory: ...", "command=<command>" (when
// not empty), then one "entry=<path>" line per entry.
std::string output_marker_text(const OutputMarker& marker);

// The marker of `dir`, or std::nullopt when dir has no valid one (absent, unreadable, not a
// regular file, or another first line).
std::optional<OutputMarker> read_output_marker(const std::filesystem::path& dir);

// Why `dir` may not be replaced by an output directory, or "" when it may (see the ownership
// rule above). The reason is a phrase such as "exists and is not a directory".
std::string output_directory_refusal(const std::filesystem::path& dir);

// Why the file dir/name may not be (re)written by slvs, or "" when it may: dir is a directory
// and dir/name is absent, or is a regular file listed by dir's marker.
std::string output_file_refusal(const std::filesystem::path& dir, const std::string& name);

// Moves `file` (a temporary file of the caller, in dir) onto dir/name after checking
// output_file_refusal again, never replacing a file that appeared meanwhile unless the marker
// lists it, and adds name to dir's marker when dir has one. Throws OutputError.
void install_output_file(const std::filesystem::path& dir, const std::string& name,
                         const std::filesystem::path& file);

// A fresh, empty directory named base.tmp-<pid>-<n> (the first n that is free; made by mkdir,
// so never an existing directory). Throws OutputError.
std::filesystem::path create_temporary_directory(const std::filesystem::path& base);

// A fresh, empty regular file named base.tmp-<pid>-<n> (the first n that is free; created with
// O_EXCL, so never an existing file). Throws OutputError.
std::filesystem::path create_temporary_file(const std::filesystem::path& base);

class StagedDirectory {
 public:
  // Creates the temporary directory (and the missing parents of target). Refuses a target that
  // output_directory_refusal refuses, the filesystem root, or a directory that contains the
  // current working directory. `command` is recorded in the marker.
  explicit StagedDirectory(const std::filesystem::path& target, std::string command = {});
  ~StagedDirectory();
  StagedDirectory(const StagedDirectory&) = delete;
  StagedDirectory& operator=(const StagedDirectory&) = delete;

  // Where to write the outputs until commit().
  const std::filesystem::path& path() const { return staging_; }
  // The final directory (absolute, normalised).
  const std::filesystem::path& target() const { return target_; }
  // path() / name.
  std::filesystem::path file(std::string_view name) const { return staging_ / name; }

  // Writes the marker (every entry of path()), checks the target again and moves the staged
  // directory onto target(). Once only.
  void commit();
  bool committed() const { return committed_; }

 private:
  std::filesystem::path target_;
  std::filesystem::path staging_;
  std::string command_;
  std::vector<std::filesystem::path> created_parents_;  // innermost last
  bool committed_ = false;
};

// Writes content to path through a temporary file in the same directory and a rename.
void write_file_atomic(const std::filesystem::path& path, std::string_view content);

// Reads a whole file; throws OutputError.
std::string read_text_file(const std::filesystem::path& path);

}  // namespace slvs::inline io
