// The cells of one CSV row of a point analysis (sweep.csv, basin.csv), written and read back in
// the same order: the text is what the journal and MPI carry, the typed record what the results
// hold. Numbers are format_number's "%.17g" (nan, inf, -inf), which reads back to the same
// double, so write(read(row)) == row for every row written here.
#pragma once

#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <slvs/model/enum_names.hpp>
#include <slvs/parallel/analysis_error.hpp>
#include <slvs/parallel/point_runner.hpp>

namespace slvs::inline analysis {

// Comma-separated cells: numbers, optional numbers (empty when absent), text (csv_text), flags
// (0/1), integers.
class CellWriter {
 public:
  void number(double v);
  void optional_number(const std::optional<double>& v);
  void text(std::string_view v);
  void flag(bool v) { add(v ? "1" : "0"); }
  void integer(long v) { add(std::to_string(v)); }
  void empty(int n = 1);
  std::string take() { return std::move(out_); }

 private:
  void add(const std::string& cell);
  std::string out_;
  bool first_ = true;
};

// The cells of a row, read in order. Throws std::invalid_argument naming the cell (by its
// position) when a cell is missing or does not parse.
class CellReader {
 public:
  explicit CellReader(std::string_view row);
  double number();
  std::optional<double> optional_number();
  std::string text();
  bool flag();
  long integer();
  std::size_t index();
  // The value of Enum named by the cell (its name table, model/enum_names.hpp).
  template <NamedEnum Enum>
  Enum choice() {
    const std::string cell = text();
    if (const std::optional<Enum> v = enum_from_string<Enum>(cell)) return *v;
    fail("unknown value '" + cell + "'");
  }
  void skip(int n = 1);
  // Throws unless every cell was read.
  void finish() const;

 private:
  const std::string& next();
  [[noreturn]] void fail(const std::string& why) const;
  std::vector<std::string> cells_;
  std::size_t at_ = 0;
};

// The records of run.rows (root only; other ranks get none), read once with
// parse(row) -> Record; run.rows is emptied. Throws AnalysisError naming the row for a row that
// does not parse (a journal edited by hand, say).
template <class Parse>
auto records_from_rows(PointRunResult& run, Parse parse) {
  std::vector<decltype(parse(std::string_view()))> records;
  records.reserve(run.rows.size());
  for (const std::string& row : run.rows) {
    try {
      records.push_back(parse(row));
    } catch (const std::invalid_argument& e) {
      throw AnalysisError("row '" + row.substr(0, 40) + "': " + e.what());
    }
  }
  run.rows.clear();
  return records;
}

}  // namespace slvs::inline analysis
