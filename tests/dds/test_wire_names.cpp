// The names on the wire (dds.ros2_naming, dds/topics.hpp) and the ROS 2 interface package made from
// idl/ at build time (idl/ros2/ros2-interfaces.cmake): one rosidl file per struct, the same fields,
// enumerations as uint32, the key kept.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "dds/topics.hpp"
#include "idl/drivePubSubTypes.h"
#include "idl/feederPubSubTypes.h"

namespace afsd::dds {
namespace {

namespace fs = std::filesystem;

std::string text_of(const fs::path& p) {
  std::ifstream in(p);
  EXPECT_TRUE(in) << p;
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The IDL is read line by line (std::regex trips GCC 12's -Wmaybe-uninitialized under the sanitizers).
std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

bool is_word(char c) { return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_'; }

// "enum NAME" anywhere in a line.
std::set<std::string> enum_names(const std::string& text) {
  std::set<std::string> out;
  for (const std::string& line : lines_of(text)) {
    const std::size_t at = line.find("enum ");
    if (at == std::string::npos) continue;
    std::size_t end = at + 5;
    while (end < line.size() && is_word(line[end])) ++end;
    if (end > at + 5) out.insert(line.substr(at + 5, end - at - 5));
  }
  return out;
}

struct IdlField {
  std::string key;  // "@key " or empty
  std::string type, name;
};
struct IdlStruct {
  std::string name;
  std::vector<IdlField> fields;
};

// "struct NAME {" at the start of a line, up to "};"; a field is "[@key ]TYPE NAME;" with TYPE made of
// word characters, '<', '>' and spaces (comment lines and anything else are skipped).
std::vector<IdlStruct> structs_of(const std::string& text) {
  std::vector<IdlStruct> out;
  bool inside = false;
  for (const std::string& line : lines_of(text)) {
    if (!inside) {
      if (line.rfind("struct ", 0) == 0 && line.size() > 9 && line.compare(line.size() - 2, 2, " {") == 0) {
        out.push_back({line.substr(7, line.size() - 9), {}});
        inside = true;
      }
      continue;
    }
    if (line.rfind("};", 0) == 0) {
      inside = false;
      continue;
    }
    std::string decl = line.substr(std::min(line.find_first_not_of(" \t"), line.size()));
    const std::size_t semicolon = decl.find(';');
    if (semicolon == std::string::npos) continue;
    decl.resize(semicolon);
    IdlField field;
    if (decl.rfind("@key ", 0) == 0) {
      field.key = "@key ";
      decl.erase(0, 5);
    }
    const std::size_t space = decl.rfind(' ');
    if (space == std::string::npos || space == 0) continue;
    field.type = decl.substr(0, space);
    field.name = decl.substr(space + 1);
    const auto type_char = [](char c) { return is_word(c) || c == '<' || c == '>' || c == ' '; };
    if (field.name.empty() || !std::all_of(field.name.begin(), field.name.end(), is_word) ||
        !std::all_of(field.type.begin(), field.type.end(), type_char)) {
      continue;
    }
    out.back().fields.push_back(field);
  }
  return out;
}

TEST(WireNames, AfsdNamingKeepsTheNames) {
  EXPECT_EQ(wire_topic_name(kSetpointTopic, Naming::kAfsd), "afsd/setpoint");
  EXPECT_EQ(wire_type_name(msg::FeederSetpointPubSubType().getName(), Naming::kAfsd), "afsd::msg::FeederSetpoint");
}

TEST(WireNames, Ros2NamingIsWhatFastddsgenTyperos2Generates) {
  EXPECT_EQ(wire_topic_name(kSetpointTopic, Naming::kRos2), "rt/afsd/setpoint");
  EXPECT_EQ(wire_topic_name(kCommandReplyTopic, Naming::kRos2), "rt/afsd/command_reply");
  EXPECT_EQ(wire_type_name(msg::FeederSetpointPubSubType().getName(), Naming::kRos2),
            "afsd::msg::dds_::FeederSetpoint_");
  EXPECT_EQ(wire_type_name(msg::DriveStatePubSubType().getName(), Naming::kRos2), "afsd::msg::dds_::DriveState_");
}

TEST(Ros2Package, EveryStructOfTheIdlIsAMessageWithItsFields) {
  const fs::path pkg = fs::path(AFSD_ROS2_PACKAGE_DIR);
  EXPECT_NE(text_of(pkg / "package.xml").find("<name>afsd</name>"), std::string::npos);
  EXPECT_TRUE(fs::exists(pkg / "CMakeLists.txt"));
  const std::set<std::string> enums = enum_names(text_of(fs::path(AFSD_SOURCE_DIR) / "idl" / "common.idl"));
  ASSERT_FALSE(enums.empty());
  std::size_t structs = 0;
  for (const auto& idl : fs::directory_iterator(fs::path(AFSD_SOURCE_DIR) / "idl")) {
    if (idl.path().extension() != ".idl") continue;
    for (const IdlStruct& s : structs_of(text_of(idl.path()))) {
      ++structs;
      const fs::path message = pkg / "msg" / (s.name + ".idl");
      ASSERT_TRUE(fs::exists(message)) << message;
      const std::string ros = text_of(message);
      EXPECT_NE(ros.find("module afsd {\n  module msg {"), std::string::npos) << message;
      EXPECT_EQ(ros.find("#include"), std::string::npos) << message;
      ASSERT_FALSE(s.fields.empty()) << message;
      // Field by field, in order: the same name and type, an enum as uint32.
      std::size_t at = 0;
      for (const IdlField& f : s.fields) {
        const std::string type = enums.count(f.type) != 0 ? "uint32" : f.type;
        const std::string field = f.key + type + " " + f.name + ";";
        const std::size_t found = ros.find(field, at);
        ASSERT_NE(found, std::string::npos) << message << ": " << field;
        at = found + field.size();
      }
    }
  }
  EXPECT_GE(structs, 11u);
  EXPECT_NE(text_of(pkg / "msg" / "DriveState.idl").find("@key unsigned short node_id;"), std::string::npos);
}

}  // namespace
}  // namespace afsd::dds
