<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<!-- The ROS 2 interface package of afsd-feeder's DDS types (docs/dds-interop.md). Named afsd, as
     the IDL module is: ROS 2 derives the DDS type name from the package (afsd::msg::dds_::Name_). -->
<package format="3">
  <name>afsd</name>
  <version>0.1.0</version>
  <description>afsd-feeder's DDS topic types as ROS 2 messages (dds.ros2_naming: true)</description>
  <maintainer email="afsd-feeder@localhost">afsd-feeder</maintainer>
  <license>unlicensed (no license granted)</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>
  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
