#include "pipeline/core/text_table.h"

#include <bzlib.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "pipeline/core/errors.h"

namespace vismap {

static bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

static std::string Bunzip(const std::string& path, const std::string& compressed) {
  bz_stream stream;
  std::memset(&stream, 0, sizeof(stream));
  if (BZ2_bzDecompressInit(&stream, 0, 0) != BZ_OK) ThrowInputError(path, 0, "cannot start bzip2 decoder");
  std::string out;
  std::vector<char> buffer(1 << 20);
  stream.next_in = const_cast<char*>(compressed.data());
  stream.avail_in = static_cast<unsigned>(compressed.size());
  int status = BZ_OK;
  while (status == BZ_OK) {
    stream.next_out = buffer.data();
    stream.avail_out = static_cast<unsigned>(buffer.size());
    status = BZ2_bzDecompress(&stream);
    out.append(buffer.data(), buffer.size() - stream.avail_out);
    if (status == BZ_OK && stream.avail_in == 0 && stream.avail_out != 0) break;
  }
  BZ2_bzDecompressEnd(&stream);
  if (status != BZ_STREAM_END) ThrowInputError(path, 0, "corrupt or truncated bzip2 data");
  return out;
}

std::string ReadTextFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) ThrowInputError(path, 0, "cannot open file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  if (EndsWith(path, ".bz2")) return Bunzip(path, buffer.str());
  return buffer.str();
}

// Splits on ',' (with optional spaces) or on runs of whitespace.
static bool ParseRow(const std::string& line, std::vector<double>* values, std::string* bad_token) {
  values->clear();
  const char* p = line.c_str();
  while (*p) {
    while (*p == ' ' || *p == '\t' || *p == '\r') ++p;
    if (!*p) break;
    if (*p == ',') {  // empty field
      *bad_token = "(empty field)";
      return false;
    }
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(p, &end);
    if (end == p) {
      const char* q = p;
      while (*q && *q != ',' && *q != ' ' && *q != '\t') ++q;
      *bad_token = std::string(p, q);
      return false;
    }
    if (*end && *end != ',' && *end != ' ' && *end != '\t' && *end != '\r') {
      const char* q = p;
      while (*q && *q != ',' && *q != ' ' && *q != '\t') ++q;
      *bad_token = std::string(p, q);
      return false;
    }
    values->push_back(v);
    p = end;
    while (*p == ' ' || *p == '\t' || *p == '\r') ++p;
    if (*p == ',') {
      ++p;
      while (*p == ' ' || *p == '\t' || *p == '\r') ++p;
      if (!*p) {
        *bad_token = "(empty field)";
        return false;
      }
    }
  }
  return true;
}

// A header names its columns: none of its fields is a number. A line with some numbers and
// some garbage is a corrupt data row, never skipped as a header.
static bool LooksLikeHeader(const std::string& line) {
  const char* p = line.c_str();
  while (*p) {
    while (*p == ' ' || *p == '\t' || *p == '\r' || *p == ',') ++p;
    if (!*p) break;
    const char* q = p;
    while (*q && *q != ',' && *q != ' ' && *q != '\t' && *q != '\r') ++q;
    const std::string token(p, q);
    char* end = nullptr;
    std::strtod(token.c_str(), &end);
    if (end != token.c_str() && *end == '\0') return false;
    p = q;
  }
  return true;
}

TextTable ReadTextTable(const std::string& path, const TextTableOptions& options) {
  const std::string text = ReadTextFile(path);
  TextTable table;
  table.source = path;
  std::istringstream in(text);
  std::string line;
  int line_number = 0;
  int expected_columns = -1;
  bool first_content = true;
  std::vector<double> values;
  while (std::getline(in, line)) {
    ++line_number;
    size_t start = line.find_first_not_of(" \t\r");
    if (start == std::string::npos || line[start] == options.comment) continue;
    std::string bad;
    if (!ParseRow(line, &values, &bad)) {
      if (first_content && options.allow_header && LooksLikeHeader(line)) {
        first_content = false;
        continue;
      }
      ThrowInputError(path, line_number, "not a number: '" + bad + "'");
    }
    first_content = false;
    const int n = static_cast<int>(values.size());
    if (!options.columns.empty()) {
      bool ok = false;
      for (int c : options.columns) ok = ok || c == n;
      if (!ok) {
        std::string want;
        for (int c : options.columns) want += (want.empty() ? "" : " or ") + std::to_string(c);
        ThrowInputError(path, line_number, "expected " + want + " columns, found " + std::to_string(n));
      }
    }
    if (expected_columns < 0) expected_columns = n;
    else if (n != expected_columns)
      ThrowInputError(path, line_number, "expected " + std::to_string(expected_columns) + " columns like the lines before, found " + std::to_string(n));
    if (options.require_finite) {
      for (int i = 0; i < n; ++i)
        if (!std::isfinite(values[i]))
          ThrowInputError(path, line_number, "column " + std::to_string(i + 1) + " is not finite");
    }
    table.rows.push_back(values);
    table.line_numbers.push_back(line_number);
  }
  if (table.rows.empty()) ThrowInputError(path, 0, "file holds no data rows");
  return table;
}

}  // namespace vismap
