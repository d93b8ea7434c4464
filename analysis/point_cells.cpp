#include <slvs/analysis/point_cells.hpp>

#include <cerrno>
#include <cstdlib>
#include <stdexcept>

#include <slvs/io/csv.hpp>
#include <slvs/servo/trajectory_io.hpp>

namespace slvs::inline analysis {

void CellWriter::number(double v) {
  add(format_number(v));
}
void CellWriter::optional_number(const std::optional<double>& v) {
  add(v ? format_number(*v) : std::string());
}
void CellWriter::text(std::string_view v) {
  add(csv_text(v));
}
void CellWriter::empty(int n) {
  for (int i = 0; i < n; ++i) add("");
}
void CellWriter::add(const std::string& cell) {
  if (!first_) out_ += ',';
  first_ = false;
  out_ += cell;
}

CellReader::CellReader(std::string_view row) : cells_(csv_split(row)) {}

const std::string& CellReader::next() {
  if (at_ >= cells_.size()) fail("missing");
  return cells_[at_++];
}

void CellReader::fail(const std::string& why) const {
  throw std::invalid_argument("cell " + std::to_string(at_) + ": " + why);
}

double CellReader::number() {
  const std::string& cell = next();
  if (cell.empty()) fail("expected a number, got an empty cell");
  char* end = nullptr;
  const double v = std::strtod(cell.c_str(), &end);
  if (end != cell.c_str() + cell.size()) fail("expected a number, got '" + cell + "'");
  return v;
}

std::optional<double> CellReader::optional_number() {
  if (at_ < cells_.size() && cells_[at_].empty()) {
    ++at_;
    return std::nullopt;
  }
  return number();
}

std::string CellReader::text() {
  return next();
}

bool CellReader::flag() {
  const std::string& cell = next();
  if (cell != "0" && cell != "1") fail("expected 0 or 1, got '" + cell + "'");
  return cell == "1";
}

long CellReader::integer() {
  const std::string& cell = next();
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(cell.c_str(), &end, 10);
  if (cell.empty() || end != cell.c_str() + cell.size() || errno == ERANGE)
    fail("expected an integer, got '" + cell + "'");
  return v;
}

std::size_t CellReader::index() {
  const long v = integer();
  if (v < 0) fail("expected an index >= 0");
  return std::size_t(v);
}

void CellReader::skip(int n) {
  for (int i = 0; i < n; ++i) (void)next();
}

void CellReader::finish() const {
  if (at_ != cells_.size())
    throw std::invalid_argument(std::to_string(cells_.size() - at_) + " cells too many");
}

}  // namespace slvs::inline analysis
