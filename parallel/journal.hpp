// The journal of a point run (run_points, point_runner.hpp): a directory holding manifest.txt
// (the key=value lines identifying the run) and journal.csv, to which each completed point is
// appended as "<row>\t<checksum>\n" (FNV-1a 64, 16 hex digits) in one write(2); locked (flock)
// while a run uses it. On reload, a line without its final newline or with a wrong checksum is
// dropped. Root rank only.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace slvs::inline parallel {

using Manifest = std::vector<std::pair<std::string, std::string>>;

// The journal directory of one run, held (flock) while the object lives. An existing directory
// is used only when it is a journal slvs made (is_journal_directory) or empty; a new one is made
// complete in a fresh sibling, locked, then renamed into place. Throws AnalysisError for a
// directory slvs did not make, one in use, an interrupted run without `resume`, or a manifest
// that differs (naming the first differing key); OutputError for file failures. On resumption
// the intact rows are loaded into rows[index] / have[index] (`loaded` counts them).
class Journal {
 public:
  Journal(const std::filesystem::path& dir, bool resume, const Manifest& manifest,
          std::size_t count, std::vector<std::string>& rows, std::vector<char>& have,
          std::size_t& loaded);
  ~Journal();
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;

  // Appends whole journal lines (journal_line) in one write.
  void append(std::string_view lines);

 private:
  std::filesystem::path journal_path() const;
  // Locks dir/lock (created if missing). The lock follows the file when dir is renamed.
  void lock(const std::filesystem::path& dir);
  // A new journal: manifest, empty journal and held lock in a fresh sibling, renamed onto dir_
  // (absent or empty), so that dir_ never holds a partial journal.
  void create(const Manifest& manifest);
  void check_manifest(const std::string& text, const Manifest& expected);
  // Keeps the complete, intact lines of the journal and rewrites it with only those.
  std::size_t load(std::size_t count, std::vector<std::string>& rows, std::vector<char>& have);

  std::filesystem::path dir_;
  int fd_ = -1;
  int lock_fd_ = -1;
};

// One journal line: the row, a tab, its checksum, a newline.
std::string journal_line(std::string_view row);

// The index at the start of a row ("<index>,..."), or false.
bool row_index(std::string_view row, std::size_t& index);

// True when dir/manifest.txt is a regular file starting with the manifest's first line: a
// journal directory slvs made.
bool is_journal_directory(const std::filesystem::path& dir);

// The journal directory of an output directory: DIR.partial beside DIR (absolute, normalised).
std::filesystem::path journal_directory_for(const std::filesystem::path& out);

// Removes a journal directory slvs made: its own files (manifest.txt, journal.csv, lock, their
// temporary files), then the directory if that left it empty. Anything else stays; a directory
// that is not a journal is not touched. No error when absent.
void remove_journal(const std::filesystem::path& journal_dir);

}  // namespace slvs::inline parallel
