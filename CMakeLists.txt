cmake_minimum_required(VERSION 3.10)
project(vegetation_nav)

# Noetic (gcc 9) is the oldest toolchain we support: stay within C++17.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

option(VEGNAV_WERROR "Treat warnings in our own code as errors" ON)
set(VEGNAV_WARNINGS -Wall -Wextra)
if(VEGNAV_WERROR)
  list(APPEND VEGNAV_WARNINGS -Werror)
endif()

set(ROS_COMPONENTS roscpp nodelet pluginlib tf2 tf2_ros tf2_msgs message_filters
    sensor_msgs nav_msgs geometry_msgs visualization_msgs std_msgs diagnostic_updater
    diagnostic_msgs rosbag std_srvs dynamic_reconfigure)
find_package(catkin REQUIRED COMPONENTS ${ROS_COMPONENTS})
find_package(Eigen3 REQUIRED)
find_package(Threads REQUIRED)
find_package(octomap REQUIRED)
find_package(ompl REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
find_library(LIBSVM_LIBRARY NAMES svm REQUIRED)
find_path(LIBSVM_INCLUDE_DIR NAMES svm.h PATH_SUFFIXES libsvm REQUIRED)

file(GLOB_RECURSE VEGNAV_CORE_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/core/*.cpp)
file(GLOB_RECURSE VEGNAV_MAP_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/core/map/*.cpp)
file(GLOB_RECURSE VEGNAV_PLANNING_SOURCES CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/src/core/planning/*.cpp)
if(VEGNAV_MAP_SOURCES)
  list(REMOVE_ITEM VEGNAV_CORE_SOURCES ${VEGNAV_MAP_SOURCES})
endif()
if(VEGNAV_PLANNING_SOURCES)
  list(REMOVE_ITEM VEGNAV_CORE_SOURCES ${VEGNAV_PLANNING_SOURCES})
endif()
set(VEGNAV_CATKIN_LIBS vegetation_nav_core vegetation_nav_nodelets)
if(VEGNAV_MAP_SOURCES)
  list(APPEND VEGNAV_CATKIN_LIBS vegetation_nav_map)
endif()
if(VEGNAV_PLANNING_SOURCES)
  list(APPEND VEGNAV_CATKIN_LIBS vegetation_nav_planning)
endif()

# cfg/<Nodelet>Reconfigure.cfg: the values tuned at run time (docs/ros.md), served by
# ros/reconfigure.hpp. Generated headers land in devel/include/vegetation_nav/.
file(GLOB VEGNAV_CFG_FILES RELATIVE ${PROJECT_SOURCE_DIR} CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/cfg/*.cfg)
# The macro adds devel/include to every target of this directory; only the ROS glue needs it
# (added below), and leaving the core's compile lines alone keeps their ccache entries.
get_directory_property(VEGNAV_DIR_INCLUDES INCLUDE_DIRECTORIES)
generate_dynamic_reconfigure_options(${VEGNAV_CFG_FILES})
set_directory_properties(PROPERTIES INCLUDE_DIRECTORIES "${VEGNAV_DIR_INCLUDES}")

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES ${VEGNAV_CATKIN_LIBS}
  CATKIN_DEPENDS ${ROS_COMPONENTS}
)

# ---------------------------------------------------------------------------------------
# The ROS-free core, one folder per pipeline stage (src/core/<stage>/, headers in
# include/vegetation_nav/core/<stage>/). Catkin include paths are deliberately not visible
# here, and test ros_free_core fails if a core file includes a ROS header anyway (Debian installs
# them in /usr/include, so the compiler alone would not notice).
#   vegetation_nav_core      every stage but map/ and planning/ (Eigen, libsvm, FFTW3)
#   vegetation_nav_map       src/core/map/ (OctoMap): linked only by what uses the map
#   vegetation_nav_planning  src/core/planning/ (OMPL): linked only by what plans
add_library(vegetation_nav_core SHARED ${VEGNAV_CORE_SOURCES})
target_include_directories(vegetation_nav_core PUBLIC
  ${PROJECT_SOURCE_DIR}/include ${EIGEN3_INCLUDE_DIR} ${LIBSVM_INCLUDE_DIR})
target_link_libraries(vegetation_nav_core PUBLIC
  ${LIBSVM_LIBRARY} PkgConfig::FFTW3 Threads::Threads)
target_compile_options(vegetation_nav_core PRIVATE ${VEGNAV_WARNINGS})
# Where config/ lives when neither ROS_PACKAGE_PATH nor the working directory tell (a tool run
# from anywhere in a devel space; __FILE__ is relative under ccache's CCACHE_BASEDIR).
target_compile_definitions(vegetation_nav_core PRIVATE VEGNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set(VEGNAV_CORE_LIBS vegetation_nav_core)
if(VEGNAV_MAP_SOURCES)
  add_library(vegetation_nav_map SHARED ${VEGNAV_MAP_SOURCES})
  target_include_directories(vegetation_nav_map SYSTEM PUBLIC ${OCTOMAP_INCLUDE_DIRS})
  target_link_libraries(vegetation_nav_map PUBLIC vegetation_nav_core ${OCTOMAP_LIBRARIES})
  target_compile_options(vegetation_nav_map PRIVATE ${VEGNAV_WARNINGS})
  list(APPEND VEGNAV_CORE_LIBS vegetation_nav_map)
endif()
if(VEGNAV_PLANNING_SOURCES)
  add_library(vegetation_nav_planning SHARED ${VEGNAV_PLANNING_SOURCES})
  target_include_directories(vegetation_nav_planning SYSTEM PUBLIC ${OMPL_INCLUDE_DIRS})
  target_link_libraries(vegetation_nav_planning PUBLIC vegetation_nav_core ${OMPL_LIBRARIES})
  target_compile_options(vegetation_nav_planning PRIVATE ${VEGNAV_WARNINGS})
  list(APPEND VEGNAV_CORE_LIBS vegetation_nav_planning)
endif()
set_target_properties(${VEGNAV_CORE_LIBS} PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_LIB_DESTINATION})

# ---------------------------------------------------------------------------------------
# vegetation_nav_nodelets: thin ROS glue (message conversions in src/ros, one nodelet per
# src/nodelets/*.cpp).
file(GLOB VEGNAV_ROS_SOURCES CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/src/ros/*.cpp ${PROJECT_SOURCE_DIR}/src/nodelets/*.cpp)
add_library(vegetation_nav_nodelets SHARED ${VEGNAV_ROS_SOURCES})
target_include_directories(vegetation_nav_nodelets SYSTEM PUBLIC ${catkin_INCLUDE_DIRS})
# The generated dynamic_reconfigure headers (system: -Werror is for our code), private so that
# the tools' compile lines, and their ccache entries, stay as they were.
set(VEGNAV_GENERATED_INCLUDE ${CATKIN_DEVEL_PREFIX}/${CATKIN_GLOBAL_INCLUDE_DESTINATION})
target_include_directories(vegetation_nav_nodelets SYSTEM PRIVATE ${VEGNAV_GENERATED_INCLUDE})
target_link_libraries(vegetation_nav_nodelets PUBLIC ${VEGNAV_CORE_LIBS} ${catkin_LIBRARIES})
target_compile_options(vegetation_nav_nodelets PRIVATE ${VEGNAV_WARNINGS})
add_dependencies(vegetation_nav_nodelets ${catkin_EXPORTED_TARGETS} ${PROJECT_NAME}_gencfg)

# ---------------------------------------------------------------------------------------
# Tools: every src/tools/<name>.cpp is `rosrun vegetation_nav <name>`.
file(GLOB VEGNAV_TOOL_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/tools/*.cpp)
foreach(src ${VEGNAV_TOOL_SOURCES})
  get_filename_component(tool ${src} NAME_WE)
  add_executable(${tool} ${src})
  target_link_libraries(${tool} vegetation_nav_nodelets ${VEGNAV_CORE_LIBS})
  target_compile_options(${tool} PRIVATE ${VEGNAV_WARNINGS})
  set_target_properties(${tool} PROPERTIES
    RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})
  install(TARGETS ${tool} RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
  list(APPEND VEGNAV_TOOLS ${tool})
  list(APPEND VEGNAV_TOOL_LINKS
    COMMAND ${CMAKE_COMMAND} -E create_symlink $<TARGET_FILE:${tool}> ${PROJECT_SOURCE_DIR}/bin/${tool})
endforeach()
# Stock rosrun skips every path under <package>/build/, which is where this repository's devel
# space lives; links in <package>/bin/ (git-ignored) let `rosrun vegetation_nav <tool>` find
# the tools. roslaunch and nodelet loading do not need them.
add_custom_target(rosrun_links ALL
  COMMAND ${CMAKE_COMMAND} -E make_directory ${PROJECT_SOURCE_DIR}/bin
  ${VEGNAV_TOOL_LINKS}
  VERBATIM)
add_dependencies(rosrun_links ${VEGNAV_TOOLS})

# ---------------------------------------------------------------------------------------
# Fuzz targets (clang + libFuzzer only): every fuzz/fuzz_<name>.cpp.
# Built by `tests` and run by ctest when clang++ is found (see fuzz/CMakeLists.txt).
if(CATKIN_ENABLE_TESTING)
  add_subdirectory(fuzz)
endif()

install(TARGETS ${VEGNAV_CORE_LIBS} vegetation_nav_nodelets
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(DIRECTORY include/vegetation_nav/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(DIRECTORY launch rviz config urdf DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

# ---------------------------------------------------------------------------------------
if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  find_package(roslaunch REQUIRED)
  # test/core/<stage>/test_<name>.cpp: gtests of the ROS-free core (names unique across stages).
  file(GLOB_RECURSE VEGNAV_CORE_TESTS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/test/core/test_*.cpp)
  foreach(src ${VEGNAV_CORE_TESTS})
    get_filename_component(name ${src} NAME_WE)
    catkin_add_gtest(${name} ${src} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/test)
    target_link_libraries(${name} ${VEGNAV_CORE_LIBS} gtest_main)
    target_compile_options(${name} PRIVATE ${VEGNAV_WARNINGS})
  endforeach()
  # test/ros/test_<name>.cpp: gtests of the ROS glue (conversions, nodelet helpers).
  file(GLOB VEGNAV_ROS_TESTS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/test/ros/test_*.cpp)
  foreach(src ${VEGNAV_ROS_TESTS})
    get_filename_component(name ${src} NAME_WE)
    catkin_add_gtest(${name} ${src} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/test)
    target_link_libraries(${name} vegetation_nav_nodelets ${VEGNAV_CORE_LIBS} gtest_main)
    target_include_directories(${name} SYSTEM PRIVATE ${VEGNAV_GENERATED_INCLUDE})
    target_compile_options(${name} PRIVATE ${VEGNAV_WARNINGS})
  endforeach()
  # test/rostest/<name>.test: rostests; test/rostest/node_<name>.cpp: their C++ test nodes.
  file(GLOB VEGNAV_ROSTEST_NODES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/test/rostest/node_*.cpp)
  foreach(src ${VEGNAV_ROSTEST_NODES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} EXCLUDE_FROM_ALL ${src})
    target_link_libraries(${name} vegetation_nav_nodelets ${VEGNAV_CORE_LIBS} ${GTEST_LIBRARIES})
    target_include_directories(${name} SYSTEM PRIVATE ${GTEST_INCLUDE_DIRS})
    target_compile_options(${name} PRIVATE ${VEGNAV_WARNINGS})
    set_target_properties(${name} PROPERTIES
      RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})
    add_dependencies(tests ${name})
  endforeach()
  file(GLOB VEGNAV_ROSTESTS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/test/rostest/*.test)
  foreach(t ${VEGNAV_ROSTESTS})
    add_rostest(${t})
  endforeach()
  # The ROS-free core is checked, not promised (test/scripts/check_ros_free_core.sh); the
  # second test proves the check fails on a core header that includes <ros/ros.h>.
  set(vegnav_core_lib_files)
  foreach(lib ${VEGNAV_CORE_LIBS})
    list(APPEND vegnav_core_lib_files $<TARGET_FILE:${lib}>)
  endforeach()
  add_test(NAME ros_free_core
    COMMAND ${PROJECT_SOURCE_DIR}/test/scripts/check_ros_free_core.sh ${PROJECT_SOURCE_DIR}
            ${vegnav_core_lib_files})
  set(vegnav_bad_core ${CMAKE_CURRENT_BINARY_DIR}/ros_free_fixture)
  file(WRITE ${vegnav_bad_core}/include/vegetation_nav/core/sweep/bad.hpp
       "#pragma once\n#include <ros/ros.h>\n")
  add_test(NAME ros_free_core_detects_ros_include
    COMMAND ${PROJECT_SOURCE_DIR}/test/scripts/check_ros_free_core.sh ${vegnav_bad_core})
  set_tests_properties(ros_free_core_detects_ros_include PROPERTIES
    PASS_REGULAR_EXPRESSION "core/sweep/bad.hpp:2:#include <ros/ros.h>")
  # label_bag's bag path with --mode fixed on a simulated campus bag (issue: one front end).
  add_test(NAME label_bag_fixed_campus
    COMMAND ${PROJECT_SOURCE_DIR}/test/scripts/label_bag_fixed_campus.sh
            ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION}
            ${CMAKE_CURRENT_BINARY_DIR}/label_bag_fixed_campus)
  # process_bag's whole pipeline on a tiny campus bag: map, grids, path and map metrics.
  add_test(NAME process_bag_map
    COMMAND ${PROJECT_SOURCE_DIR}/test/scripts/process_bag_map.sh
            ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION}
            ${CMAKE_CURRENT_BINARY_DIR}/process_bag_map)
  # Users' own data: train_remission --feature-box, evaluate_remission --model --test-set.
  add_test(NAME remission_user_data
    COMMAND ${PROJECT_SOURCE_DIR}/test/scripts/remission_user_data.sh
            ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION}
            ${CMAKE_CURRENT_BINARY_DIR}/remission_user_data)
  # rviz/vegetation_nav.rviz under Xvfb: not blank, green and blue map cells.
  add_test(NAME rviz_render
    COMMAND ${PROJECT_SOURCE_DIR}/test/scripts/rviz_render.sh
            ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION}
            ${CMAKE_CURRENT_BINARY_DIR}/rviz_render)
  file(GLOB VEGNAV_LAUNCH_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/launch/*.launch)
  foreach(l ${VEGNAV_LAUNCH_FILES})
    roslaunch_add_file_check(${l} USE_TEST_DEPENDENCIES)
  endforeach()
endif()
