// Reading numeric text tables (CSV with ',' or ', ', or whitespace separated), plain or
// bzip2-compressed (".bz2"), with errors that name the file and line.
#pragma once

#include <string>
#include <vector>

namespace vismap {

struct TextTableOptions {
  // Accepted column counts; empty accepts any count (but all rows must agree).
  std::vector<int> columns;
  // Lines starting with this are skipped; so are blank lines.
  char comment = '#';
  // Skip a first line that does not parse as numbers (a header).
  bool allow_header = true;
  // Reject NaN and infinity.
  bool require_finite = true;
};

struct TextTable {
  std::vector<std::vector<double>> rows;
  std::vector<int> line_numbers;  // 1-based line of each row, for messages
  std::string source;
};

// Throws InputError on a missing or empty file, a bad number, a wrong column count, NaN/inf.
TextTable ReadTextTable(const std::string& path, const TextTableOptions& options);

// Whole file as text; decompresses ".bz2". InputError when unreadable.
std::string ReadTextFile(const std::string& path);

}  // namespace vismap
