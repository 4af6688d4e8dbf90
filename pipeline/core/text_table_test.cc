#include "pipeline/core/text_table.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "pipeline/core/errors.h"

namespace vismap {
namespace {

std::string Write(const std::string& name, const std::string& text) {
  const std::string path = (std::filesystem::temp_directory_path() / ("vismap_tt_" + name)).string();
  std::ofstream(path) << text;
  return path;
}

std::string ErrorOf(const std::string& path, const TextTableOptions& o) {
  try {
    ReadTextTable(path, o);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(TextTable, ReadsCommaSpaceAndWhitespace) {
  TextTableOptions o;
  const TextTable a = ReadTextTable(Write("a.csv", "1.5, 2, 3\n4,5,6\n"), o);
  ASSERT_EQ(a.rows.size(), 2u);
  EXPECT_DOUBLE_EQ(a.rows[0][0], 1.5);
  EXPECT_DOUBLE_EQ(a.rows[1][2], 6.0);
  const TextTable b = ReadTextTable(Write("b.txt", "# comment\n1 2  3\n\n4\t5 6\n"), o);
  EXPECT_EQ(b.line_numbers[1], 4);
  const TextTable h = ReadTextTable(Write("h.csv", "t,x,y\n1,2,3\n"), o);
  EXPECT_EQ(h.rows.size(), 1u);
}

TEST(TextTable, ErrorsNameFileAndLine) {
  TextTableOptions o;
  o.columns = {3};
  EXPECT_NE(ErrorOf(Write("c.csv", "1,2,3\n1,2\n"), o).find("vismap_tt_c.csv:2: expected 3 columns"), std::string::npos);
  EXPECT_NE(ErrorOf(Write("d.csv", "1,2,3\n1,nan,3\n"), o).find(":2: column 2 is not finite"), std::string::npos);
  EXPECT_NE(ErrorOf(Write("e.csv", ""), o).find("no data rows"), std::string::npos);
  EXPECT_NE(ErrorOf(Write("f.csv", "1,2,3\n1,x,3\n"), o).find(":2: not a number"), std::string::npos);
  EXPECT_NE(ErrorOf("/nonexistent/file.csv", o).find("cannot open"), std::string::npos);
}

}  // namespace
}  // namespace vismap
