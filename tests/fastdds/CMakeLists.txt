# The Fast DDS peer of folla's interop tests: one executable, `folla_fastdds_peer`, that
# speaks to the nodes as rmw_fastrtps would (ROS 2 type and topic names, rclpy's default
# QoS, the request/reply mapping of ROS 2 services and actions).
#
# The type support is generated at build time by fastddsgen from idl/*.idl; nothing
# generated is committed. launch_scripts/setup configures and builds this into
# target/fastdds (`cmake -S tests/fastdds -B target/fastdds && cmake --build target/fastdds`).
#
# FOLLA_ROS_DISTRO selects the layout of nav2_msgs/action/NavigateToPose: jazzy (default,
# the result has error_code and error_msg) or humble (the result is std_msgs/Empty).
cmake_minimum_required(VERSION 3.16)
project(folla_fastdds_peer CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
    set(CMAKE_BUILD_TYPE Release)
endif()

set(FOLLA_ROS_DISTRO "jazzy" CACHE STRING "ROS 2 distribution whose NavigateToPose layout to use")
set_property(CACHE FOLLA_ROS_DISTRO PROPERTY STRINGS jazzy humble)

find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_program(FASTDDSGEN fastddsgen REQUIRED)

set(IDL_DIR ${CMAKE_CURRENT_SOURCE_DIR}/idl)
set(GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(NAV_IDL navigate_to_pose_${FOLLA_ROS_DISTRO})
set(IDLS ros_types ${NAV_IDL})

set(GEN_SOURCES)
set(IDL_FILES)
foreach(idl ${IDLS})
    list(APPEND IDL_FILES ${IDL_DIR}/${idl}.idl)
    list(APPEND GEN_SOURCES ${GEN_DIR}/${idl}.cxx ${GEN_DIR}/${idl}PubSubTypes.cxx)
endforeach()

add_custom_command(
    OUTPUT ${GEN_SOURCES}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${GEN_DIR}
    COMMAND ${FASTDDSGEN} -replace -d ${GEN_DIR} -I ${IDL_DIR} ${IDL_FILES}
    DEPENDS ${IDL_FILES}
    COMMENT "fastddsgen: type support of the ROS 2 messages"
    VERBATIM)

add_executable(folla_fastdds_peer src/main.cpp src/commands.cpp ${GEN_SOURCES})
target_include_directories(folla_fastdds_peer PRIVATE ${GEN_DIR} src)
target_compile_definitions(folla_fastdds_peer PRIVATE
    FOLLA_NAV_HEADER="${NAV_IDL}PubSubTypes.h"
    FOLLA_ROS_DISTRO="${FOLLA_ROS_DISTRO}")
if(FOLLA_ROS_DISTRO STREQUAL "humble")
    target_compile_definitions(folla_fastdds_peer PRIVATE FOLLA_HUMBLE=1)
endif()
target_compile_options(folla_fastdds_peer PRIVATE -Wall -Wextra)
target_link_libraries(folla_fastdds_peer fastrtps fastcdr)
