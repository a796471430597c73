// The names on the wire (dds.ros2_naming, dds/topics.hpp) and the ROS 2 interface package made from
// idl/ at build time (idl/ros2/ros2-interfaces.cmake): one rosidl file per struct, the same fields,
// enumerations as uint32, the key kept.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>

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
  static const std::regex struct_re(R"(\nstruct (\w+) \{([^}]*)\};)");
  static const std::regex field_re(R"(\n\s*(@key )?([\w<> ]+?) (\w+);)");
  static const std::regex enum_re(R"(enum (\w+))");
  std::set<std::string> enums;
  const std::string common = text_of(fs::path(AFSD_SOURCE_DIR) / "idl" / "common.idl");
  for (std::sregex_iterator e(common.begin(), common.end(), enum_re), end; e != end; ++e) {
    enums.insert((*e)[1]);
  }
  ASSERT_FALSE(enums.empty());
  std::size_t structs = 0;
  for (const auto& idl : fs::directory_iterator(fs::path(AFSD_SOURCE_DIR) / "idl")) {
    if (idl.path().extension() != ".idl") continue;
    const std::string source = text_of(idl.path());
    for (std::sregex_iterator s(source.begin(), source.end(), struct_re), end; s != end; ++s, ++structs) {
      const std::string name = (*s)[1], body = (*s)[2];
      const fs::path message = pkg / "msg" / (name + ".idl");
      ASSERT_TRUE(fs::exists(message)) << message;
      const std::string ros = text_of(message);
      EXPECT_NE(ros.find("module afsd {\n  module msg {"), std::string::npos) << message;
      EXPECT_EQ(ros.find("#include"), std::string::npos) << message;
      // Field by field, in order: the same name and type, an enum as uint32.
      std::size_t at = 0;
      for (std::sregex_iterator f(body.begin(), body.end(), field_re); f != end; ++f) {
        const std::string type = enums.count((*f)[2]) != 0 ? "uint32" : std::string((*f)[2]);
        const std::string field = std::string((*f)[1]) + type + " " + std::string((*f)[3]) + ";";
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
