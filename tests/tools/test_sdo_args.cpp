// afsd-cmd's commissioning arguments (tools/sdo_args.hpp): the notations it takes for an object
// (0x6060, 6060h, :SUB, Delta's P1-01), the types and their ranges, and the error for each bad one,
// naming the argument and what is allowed.
#include <gtest/gtest.h>

#include "tools/sdo_args.hpp"

namespace afsd::tools {
namespace {

// The message of the ArgumentError `f` throws ("" when it throws none).
template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const ArgumentError& e) {
    return e.what();
  }
  return "";
}

TEST(SdoArgs, ObjectsInHexWithOrWithoutSubIndex) {
  EXPECT_EQ(parse_sdo_object("0x6060").index, 0x6060);
  EXPECT_EQ(parse_sdo_object("6060h").index, 0x6060);
  EXPECT_EQ(parse_sdo_object("6060").index, 0x6060) << "an index is hex without a prefix too";
  const SdoObject o = parse_sdo_object("0x1018:4");
  EXPECT_EQ(o.index, 0x1018);
  EXPECT_EQ(o.sub, 4);
  EXPECT_EQ(parse_sdo_object("1018h:0x0A").sub, 10);
  EXPECT_FALSE(o.parameter);
}

TEST(SdoArgs, DeltaParametersAreTheirObjectsAtSubIndexZero) {
  const SdoObject p = parse_sdo_object("P1-01");
  EXPECT_EQ(p.index, 0x2101);
  EXPECT_EQ(p.sub, 0);
  EXPECT_TRUE(p.parameter);
  EXPECT_EQ(parse_sdo_object("P1-45").index, 0x212D);
  EXPECT_NE(error_of([] { parse_sdo_object("P9-01"); })
                .find("INDEX 'P9-01': 'P9-01' is not an ASD-A2 parameter; "
                      "allowed Px-yy with group x 0 .. 7"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_sdo_object("P1-01:1"); }).find("sub-index 0 only"), std::string::npos);
}

TEST(SdoArgs, BadObjectsNameTheArgumentAndTheRange) {
  EXPECT_NE(error_of([] { parse_sdo_object("zz"); }).find("INDEX 'zz': not an object; allowed 0x0001 .. 0xFFFF"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_sdo_object("0x10000"); }).find("allowed 0x0001 .. 0xFFFF"), std::string::npos);
  EXPECT_NE(error_of([] { parse_sdo_object("0x0000"); }).find("allowed 0x0001 .. 0xFFFF"), std::string::npos);
  EXPECT_NE(error_of([] { parse_sdo_object("0x6060:256"); }).find("sub-index '256' out of range; allowed 0 .. 255"),
            std::string::npos);
}

TEST(SdoArgs, NodesAndTypes) {
  EXPECT_EQ(parse_node("1"), 1);
  EXPECT_EQ(parse_node("127"), 127);
  EXPECT_NE(error_of([] { parse_node("0"); }).find("NODE '0': not a CANopen node ID; allowed 1 .. 127"),
            std::string::npos);
  EXPECT_FALSE(error_of([] { parse_node("128"); }).empty());
  EXPECT_EQ(parse_sdo_type("i16"), dds::SdoType::kI16);
  EXPECT_NE(error_of([] { parse_sdo_type("u64"); })
                .find("--type 'u64': unknown data type; allowed u8, u16, u32, i8, "
                      "i16, i32"),
            std::string::npos);
}

TEST(SdoArgs, ValuesWithinTheirTypesRange) {
  EXPECT_EQ(parse_sdo_value("255", dds::SdoType::kU8), 255);
  EXPECT_EQ(parse_sdo_value("0x0C", dds::SdoType::kU16), 12);
  EXPECT_EQ(parse_sdo_value("FFFFFFFFh", dds::SdoType::kU32), 0xFFFFFFFFLL);
  EXPECT_EQ(parse_sdo_value("-128", dds::SdoType::kI8), -128);
  EXPECT_EQ(parse_sdo_value("-2147483648", dds::SdoType::kI32), -2147483648LL);
  EXPECT_NE(error_of([] {
              parse_sdo_value("300", dds::SdoType::kU8);
            }).find("VALUE '300': out of range; allowed 0 .. 255 for u8"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_sdo_value("-1", dds::SdoType::kU16); }).find("allowed 0 .. 65535 for u16"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_sdo_value("32768", dds::SdoType::kI16); }).find("allowed -32768 .. 32767 for i16"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_sdo_value("twelve", dds::SdoType::kU8); }).find("VALUE 'twelve': not a number"),
            std::string::npos);
}

TEST(SdoArgs, AnswersForAPerson) {
  EXPECT_EQ(sdo_value_text(parse_sdo_object("P1-01"), dds::SdoType::kU16, 12, 12, 2, ""),
            "0x2101:0 (P1-01) = 12 (0x000C, u16)");
  EXPECT_EQ(sdo_value_text(parse_sdo_object("0x6083"), dds::SdoType::kNone, 0x1F4, 0x1F4, 4, ""),
            "0x6083:0 = 500 (0x000001F4, 4 bytes)");
  EXPECT_EQ(sdo_value_text(parse_sdo_object("0x60FF"), dds::SdoType::kI32, 0xFFFFFFFE, -2, 4, ""),
            "0x60FF:0 = -2 (0xFFFFFFFE, i32)");
  EXPECT_EQ(sdo_value_text(parse_sdo_object("0x1008"), dds::SdoType::kNone, 0, 0, 19, "ASDA-A2 (simulated)"),
            "0x1008:0 = 'ASDA-A2 (simulated)' (19 bytes)");
}

}  // namespace
}  // namespace afsd::tools
