// The one CSV reader: measured points (config/measured_points.hpp), afsd-model fit and calibrate,
// and afsd-plot all read their files through it, so they agree on what a file may hold:
//   - the first line is the header; a caller that names the header it expects refuses any other;
//   - a CR before the newline (a file saved on Windows) is dropped, and blanks around a field;
//   - blank lines are skipped;
//   - every row has as many fields as the header; a trailing comma ends the row with one more,
//     empty field (so "1,2," is three fields);
//   - a number is written out in full and finite (parse_number_text);
//   - a boolean is one of the words of kCsvBooleanWords (1/0, true/false or yes/no), nothing else.
// Every error is a ConfigError "FILE:LINE: column: problem", or "FILE: problem" for the whole file.
#pragma once

#include <array>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "models/yaml/yaml_reader.hpp"

namespace afsd::config {

// The boolean words, each pair {true, false}; the error for any other word lists them all.
struct CsvBooleanPair {
  const char* true_word;
  const char* false_word;
};
inline constexpr std::array<CsvBooleanPair, 3> kCsvBooleanWords{{{"1", "0"}, {"true", "false"}, {"yes", "no"}}};

struct CsvRow {
  int line = 0;                     // 1-based line in the file
  std::vector<std::string> fields;  // as many as the header has
};

class CsvTable {
 public:
  // Reads the whole file. `what` names it in "cannot open the <what>"; a non-empty expected_header
  // (comma-separated column names) must equal the file's.
  static CsvTable read(const std::filesystem::path& file, const std::string& what,
                       const std::string& expected_header = "");

  const std::string& file() const { return file_; }
  const std::vector<std::string>& header() const { return header_; }
  const std::vector<CsvRow>& rows() const { return rows_; }

  // The index of the column with this name, if there is one.
  std::optional<std::size_t> find_column(const std::string& name) const;

  double number(const CsvRow& row, std::size_t column) const;
  // A number inside `range` (the error names it).
  double number(const CsvRow& row, std::size_t column, const Range& range) const;
  bool boolean(const CsvRow& row, std::size_t column) const;

  // An error located at this row and column.
  ConfigError error(const CsvRow& row, std::size_t column, const std::string& problem) const;

 private:
  std::string file_;
  std::vector<std::string> header_;
  std::vector<CsvRow> rows_;
};

}  // namespace afsd::config
