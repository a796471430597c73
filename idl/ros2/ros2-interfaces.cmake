# cmake -DIDL_DIR=idl -DOUT_DIR=DIR -P idl/ros2/ros2-interfaces.cmake
# The ROS 2 interface package `afsd` from the project's own IDL, at build time: DIR/afsd/msg/NAME.idl
# for every struct of IDL_DIR/*.idl, in the IDL dialect rosidl reads (one struct per file, named as
# the struct, no includes), beside this folder's package.xml and CMakeLists.txt. ROS 2 names the DDS
# type of afsd/msg/NAME "afsd::msg::dds_::NAME_": the names dds.ros2_naming puts on the wire. The
# fields keep their names, types and order, so the CDR on the wire is the same; rosidl has no
# enumerations, so an enum field becomes uint32 (an IDL enum is 32 bits in CDR), its values named in
# a comment. @key stays (DriveState's node_id).
cmake_minimum_required(VERSION 3.20)
set(pkg_dir ${OUT_DIR}/afsd)
file(REMOVE_RECURSE ${pkg_dir})
file(MAKE_DIRECTORY ${pkg_dir}/msg)
get_filename_component(this_dir ${CMAKE_SCRIPT_MODE_FILE} DIRECTORY)
configure_file(${this_dir}/package.xml ${pkg_dir}/package.xml COPYONLY)
configure_file(${this_dir}/CMakeLists.txt ${pkg_dir}/CMakeLists.txt COPYONLY)

file(GLOB idl_files ${IDL_DIR}/*.idl)
# The enumerations and their values, for the comments.
set(enums "")
foreach(idl IN LISTS idl_files)
  file(READ ${idl} text)
  string(REGEX MATCHALL "enum [A-Za-z0-9_]+ {[^}]*}" blocks "${text}")
  foreach(block IN LISTS blocks)
    string(REGEX REPLACE "^enum ([A-Za-z0-9_]+) .*" "\\1" name "${block}")
    string(REGEX REPLACE "//[^\n]*" "" body "${block}")
    string(REGEX MATCHALL "[A-Z][A-Z0-9_]+" values "${body}")
    list(JOIN values " " values)
    list(APPEND enums ${name})
    set(enum_values_${name} "${values}")
  endforeach()
endforeach()

set(structs "")
foreach(idl IN LISTS idl_files)
  get_filename_component(idl_name ${idl} NAME)
  # One list entry per line: the semicolons of IDL would split a CMake list, so they travel as @SEMICOLON@.
  file(READ ${idl} text)
  string(REPLACE ";" "@SEMICOLON@" text "${text}")
  string(REPLACE "\n" ";" lines "${text}")
  set(comment "")
  set(name "")
  foreach(line IN LISTS lines)
    if(name STREQUAL "")
      if(line MATCHES "^struct ([A-Za-z0-9_]+) {")
        set(name ${CMAKE_MATCH_1})
        list(APPEND structs ${name})
        set(body "${comment}    struct ${name} {\n")
      elseif(line MATCHES "^//")
        string(APPEND comment "    ${line}\n")
      else()
        set(comment "")
      endif()
    elseif(line MATCHES "^}@SEMICOLON@")
      string(APPEND body "    };\n")
      string(REPLACE "@SEMICOLON@" ";" body "${body}")
      file(WRITE ${pkg_dir}/msg/${name}.idl
           "// Generated from idl/${idl_name} by idl/ros2/ros2-interfaces.cmake at build time.\n"
           "module afsd {\n  module msg {\n${body}  };\n};\n")
      set(name "")
      set(comment "")
    elseif(line MATCHES "^( *)(@key )?([A-Za-z0-9_]+) ([a-z0-9_]+)@SEMICOLON@(.*)$" AND CMAKE_MATCH_3 IN_LIST enums)
      set(enum ${CMAKE_MATCH_3})
      string(APPEND body "    ${CMAKE_MATCH_1}${CMAKE_MATCH_2}uint32 ${CMAKE_MATCH_4};  // afsd::msg::${enum}: "
                         "${enum_values_${enum}} (0, 1, ...)${CMAKE_MATCH_5}\n")
    else()
      string(APPEND body "    ${line}\n")
    endif()
  endforeach()
endforeach()
list(LENGTH structs count)
message(STATUS "ros2-interfaces: ${count} messages in ${pkg_dir}")
