// CSV cells and documents (the outputs of sweep and basin, and the rows the point runner
// journals and sends between processes).
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace slvs::inline io {

// The text on one line: line breaks and tabs become spaces.
std::string csv_single_line(std::string text);

// A text cell: as is, or double-quoted (quotes doubled) when it holds a comma, a quote or a
// line break (line breaks and tabs become spaces).
std::string csv_text(std::string_view text);
// A whole CSV file: the header (csv_text of each column) and the rows, one line each.
std::string csv_document(const std::vector<std::string>& columns,
                         const std::vector<std::string>& rows);
// Splits one CSV row into cells (quoted cells unquoted).
std::vector<std::string> csv_split(std::string_view row);

}  // namespace slvs::inline io
