#include <slvs/io/csv.hpp>

#include <utility>

namespace slvs::inline io {

std::string csv_single_line(std::string text) {
  for (char& c : text)
    if (c == '\n' || c == '\r' || c == '\t') c = ' ';
  return text;
}

std::string csv_text(std::string_view text) {
  std::string cell = csv_single_line(std::string(text));
  if (cell.find_first_of(",\"") == std::string::npos) return cell;
  std::string out = "\"";
  for (const char c : cell) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string csv_document(const std::vector<std::string>& columns,
                         const std::vector<std::string>& rows) {
  std::string text;
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (i > 0) text += ',';
    text += csv_text(columns[i]);
  }
  text += '\n';
  for (const std::string& row : rows) text += row + '\n';
  return text;
}

std::vector<std::string> csv_split(std::string_view row) {
  std::vector<std::string> cells;
  std::string cell;
  bool quoted_cell = false;
  for (std::size_t i = 0; i < row.size(); ++i) {
    const char c = row[i];
    if (quoted_cell) {
      if (c == '"' && i + 1 < row.size() && row[i + 1] == '"') {
        cell += '"';
        ++i;
      } else if (c == '"') {
        quoted_cell = false;
      } else {
        cell += c;
      }
    } else if (c == '"') {
      quoted_cell = true;
    } else if (c == ',') {
      cells.push_back(std::move(cell));
      cell.clear();
    } else {
      cell += c;
    }
  }
  cells.push_back(std::move(cell));
  return cells;
}

}  // namespace slvs::inline io
