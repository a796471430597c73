// The one CSV reader (config/csv_table.hpp): header check, CR and blank handling, trailing comma,
// booleans and numbers, each error as FILE:LINE: column: problem.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "config/csv_table.hpp"
#include "models/yaml/yaml_reader.hpp"

namespace afsd::config {
namespace {

class CsvTableTest : public ::testing::Test {
 protected:
  void SetUp() override {
    file_ = std::filesystem::temp_directory_path() /
            ("afsd-csv-" + std::to_string(::getpid()) + "-" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".csv");
  }
  void TearDown() override { std::filesystem::remove(file_); }
  CsvTable read(const std::string& text, const std::string& expected_header = "") {
    std::ofstream(file_) << text;
    return CsvTable::read(file_, "test file", expected_header);
  }
  // Runs `f` expecting a ConfigError; returns its message.
  template <typename F>
  static std::string error(F&& f) {
    try {
      f();
    } catch (const ConfigError& e) {
      return e.what();
    }
    ADD_FAILURE() << "no ConfigError";
    return "";
  }
  std::string at(int line) const { return file_.string() + ":" + std::to_string(line) + ": "; }

  std::filesystem::path file_;
};

TEST_F(CsvTableTest, ReadsHeaderAndRowsDroppingCrBlanksAndBlankLines) {
  const CsvTable t = read("x, flag\r\n1.5 ,yes\r\n\r\n\n-2,0\n", "x,flag");
  EXPECT_EQ(t.header(), (std::vector<std::string>{"x", "flag"}));
  ASSERT_EQ(t.rows().size(), 2u);
  EXPECT_EQ(t.rows()[0].line, 2);
  EXPECT_EQ(t.rows()[1].line, 5);
  EXPECT_DOUBLE_EQ(t.number(t.rows()[0], 0), 1.5);
  EXPECT_TRUE(t.boolean(t.rows()[0], 1));
  EXPECT_DOUBLE_EQ(t.number(t.rows()[1], 0), -2.0);
  EXPECT_FALSE(t.boolean(t.rows()[1], 1));
  EXPECT_EQ(t.find_column("flag"), std::optional<std::size_t>(1));
  EXPECT_EQ(t.find_column("y"), std::nullopt);
}

TEST_F(CsvTableTest, HeaderMismatchNamesLineOneAndTheExpectedHeader) {
  EXPECT_EQ(error([&] { read("u,omega\r\n1,2\n", "u_mm_s,omega_rpm"); }),
            at(1) + "header 'u,omega' must be u_mm_s,omega_rpm");
}

TEST_F(CsvTableTest, EmptyAndMissingFilesNameTheFile) {
  EXPECT_EQ(error([&] { read("", "a,b"); }), file_.string() + ": empty file; expected the header a,b");
  EXPECT_EQ(error([&] { read("\r\n"); }), file_.string() + ": empty file; expected a header row");
  std::filesystem::remove(file_);
  EXPECT_EQ(error([&] { CsvTable::read(file_, "test file"); }), file_.string() + ": cannot open the test file");
}

TEST_F(CsvTableTest, TrailingCommaIsOneMoreEmptyField) {
  EXPECT_EQ(error([&] { read("a,b\n1,2,\n"); }), at(2) + "expected 2 fields a,b, got 3");
  const CsvTable t = read("a,b\n1,\n");
  ASSERT_EQ(t.rows().size(), 1u);
  EXPECT_EQ(t.rows()[0].fields, (std::vector<std::string>{"1", ""}));
  EXPECT_EQ(error([&] { t.number(t.rows()[0], 1); }), at(2) + "b: '' is not a number");
}

TEST_F(CsvTableTest, BadBooleanNamesTheAcceptedWords) {
  const CsvTable t = read("x,jammed\n1,jam\n2,free\n3,TRUE\n");
  for (std::size_t i = 0; i < t.rows().size(); ++i) {
    const CsvRow& row = t.rows()[i];
    EXPECT_EQ(error([&] { t.boolean(row, 1); }),
              at(row.line) + "jammed: '" + row.fields[1] + "' must be 1/0, true/false or yes/no");
  }
  // Every word the message lists is accepted, with its value.
  for (const CsvBooleanPair& pair : kCsvBooleanWords) {
    const CsvTable words = read(std::string("jammed\n") + pair.true_word + "\n" + pair.false_word + "\n");
    EXPECT_TRUE(words.boolean(words.rows()[0], 0)) << pair.true_word;
    EXPECT_FALSE(words.boolean(words.rows()[1], 0)) << pair.false_word;
  }
}

TEST_F(CsvTableTest, BadNumberNamesFileLineAndColumn) {
  const CsvTable t = read("t_s,mfr_g_s\n0,1\n1,abc\n2,nan\n3,1e400\n4,5\n");
  EXPECT_EQ(error([&] { t.number(t.rows()[1], 1); }), at(3) + "mfr_g_s: 'abc' is not a number");
  EXPECT_EQ(error([&] { t.number(t.rows()[2], 1); }), at(4) + "mfr_g_s: 'nan' is not a number");
  EXPECT_EQ(error([&] { t.number(t.rows()[3], 1); }), at(5) + "mfr_g_s: '1e400' is not a number");
  const Range range{0.0, 2.0, "g/s"};
  EXPECT_EQ(error([&] { t.number(t.rows()[4], 1, range); }),
            at(6) + "mfr_g_s: 5 is out of range; allowed 0 <= value <= 2 g/s");
  EXPECT_EQ(error([&] { t.number(t.rows()[1], 1, range); }),
            at(3) + "mfr_g_s: 'abc' is not a number; allowed 0 <= value <= 2 g/s");
}

}  // namespace
}  // namespace afsd::config
