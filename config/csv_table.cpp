#include "config/csv_table.hpp"

#include <algorithm>
#include <fstream>
#include <sstream>

namespace afsd::config {

namespace {

std::string trim(const std::string& s) {
  const auto first = s.find_first_not_of(" \t");
  if (first == std::string::npos) return "";
  return s.substr(first, s.find_last_not_of(" \t") - first + 1);
}

std::vector<std::string> split_fields(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream split(line);
  for (std::string f; std::getline(split, f, ',');) fields.push_back(trim(f));
  if (!line.empty() && line.back() == ',') fields.emplace_back();  // getline drops a trailing empty field
  return fields;
}

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out.append(out.empty() ? "" : ",").append(n);
  return out;
}

void strip_cr(std::string& line) {
  if (!line.empty() && line.back() == '\r') line.pop_back();
}

}  // namespace

CsvTable CsvTable::read(const std::filesystem::path& path, const std::string& what,
                        const std::string& expected_header) {
  CsvTable t;
  t.file_ = path.string();
  std::ifstream in(path);
  if (!in) throw ConfigError(t.file_, 0, "", "cannot open the " + what);
  const std::string expected_text = expected_header.empty() ? "a header row" : "the header " + expected_header;
  std::string line;
  if (!std::getline(in, line)) throw ConfigError(t.file_, 0, "", "empty file; expected " + expected_text);
  strip_cr(line);
  if (trim(line).empty()) throw ConfigError(t.file_, 0, "", "empty file; expected " + expected_text);
  t.header_ = split_fields(line);
  if (!expected_header.empty() && joined(t.header_) != expected_header) {
    throw ConfigError(t.file_, 1, "", "header '" + line + "' must be " + expected_header);
  }
  for (int number = 2; std::getline(in, line); ++number) {
    strip_cr(line);
    if (trim(line).empty()) continue;
    CsvRow row{number, split_fields(line)};
    if (row.fields.size() != t.header_.size()) {
      throw ConfigError(t.file_, number, "",
                        "expected " + std::to_string(t.header_.size()) + " fields " + joined(t.header_) + ", got " +
                            std::to_string(row.fields.size()));
    }
    t.rows_.push_back(std::move(row));
  }
  return t;
}

std::optional<std::size_t> CsvTable::find_column(const std::string& name) const {
  const auto it = std::find(header_.begin(), header_.end(), name);
  if (it == header_.end()) return std::nullopt;
  return static_cast<std::size_t>(it - header_.begin());
}

ConfigError CsvTable::error(const CsvRow& row, std::size_t column, const std::string& problem) const {
  return ConfigError(file_, row.line, header_.at(column), problem);
}

double CsvTable::number(const CsvRow& row, std::size_t column) const {
  const std::string& text = row.fields.at(column);
  double v = 0.0;
  if (!parse_number_text(text, v)) throw error(row, column, "'" + text + "' is not a number");
  return v;
}

double CsvTable::number(const CsvRow& row, std::size_t column, const Range& range) const {
  const std::string& text = row.fields.at(column);
  double v = 0.0;
  if (!parse_number_text(text, v)) throw error(row, column, "'" + text + "' is not a number; " + range.describe());
  if (!range.contains(v)) throw error(row, column, text + " is out of range; " + range.describe());
  return v;
}

bool CsvTable::boolean(const CsvRow& row, std::size_t column) const {
  const std::string& text = row.fields.at(column);
  std::string words;  // "1/0, true/false or yes/no"
  for (std::size_t i = 0; i < kCsvBooleanWords.size(); ++i) {
    const CsvBooleanPair& pair = kCsvBooleanWords[i];
    if (text == pair.true_word) return true;
    if (text == pair.false_word) return false;
    words.append(i == 0                             ? ""
                 : i + 1 == kCsvBooleanWords.size() ? " or "
                                                    : ", ")
        .append(pair.true_word)
        .append("/")
        .append(pair.false_word);
  }
  throw error(row, column, "'" + text + "' must be " + words);
}

}  // namespace afsd::config
