// What the point analyses (sweep.hpp, basin.hpp) share: the text of a range, the manifest that
// identifies a run in its resume journal, and the run itself (run_points over typed records,
// carried as cells: point_cells.hpp).
#pragma once

#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <slvs/analysis/point_cells.hpp>
#include <slvs/io/csv.hpp>
#include <slvs/parallel/point_runner.hpp>
#include <slvs/scenario/scenario.hpp>

namespace slvs::inline analysis {

using Manifest = std::vector<std::pair<std::string, std::string>>;

// The result of a point analysis: typed points and what is counted of them.
template <class Point>
struct PointResults {
  std::vector<std::string> columns;  // of the CSV, "index" first
  std::vector<Point> points;         // index order (MPI: rank 0 only)
  // counts[column][value] of the analysis' vocabularies, "" for an empty cell (rank 0 only).
  std::map<std::string, std::map<std::string, std::size_t>> counts;
  PointRunResult run;  // timing, threads, processes, resumed points
};

// "KEY=LO:HI:N" (":N" left out when count is 0), numbers as format_number.
std::string range_text(const ParamRange& range);
// The range_text of each range, space-separated ("" for none).
std::string ranges_text(const std::vector<ParamRange>& ranges);

// The manifest of a point analysis: command, format 1, the scenario (scenario_to_toml), the
// command's own `entries` in order, the CSV columns (comma-joined) and the number of points.
Manifest point_manifest(const std::string& command, const Scenario& base, Manifest entries,
                        const std::vector<std::string>& columns, std::size_t points);

// The typed records of `size` points and the run's statistics (PointRunResult, rows emptied):
// compute(i) is point i's record, carried as cells(record) (journal, MPI) and read back once with
// parse(row) on rank 0 (records_from_rows). run.label defaults to `command`.
template <class Compute, class Cells, class Parse>
auto run_point_records(std::size_t size, PointRunOptions run, const std::string& command,
                       Manifest manifest, Compute compute, Cells cells, Parse parse,
                       PointRunResult& statistics) {
  if (run.label == PointRunOptions{}.label) run.label = command;
  run.manifest = std::move(manifest);
  statistics = run_points(
      size, [&](std::size_t i) { return cells(compute(i)); }, run);
  return records_from_rows(statistics, parse);
}

// The CSV document of a result: its columns, then "<index>,<cells(point)>" for every point.
template <class Point, class Cells>
std::string point_csv(const PointResults<Point>& result, Cells cells) {
  std::vector<std::string> rows;
  rows.reserve(result.points.size());
  for (const Point& p : result.points) rows.push_back(std::to_string(p.index) + ',' + cells(p));
  return csv_document(result.columns, rows);
}

}  // namespace slvs::inline analysis
