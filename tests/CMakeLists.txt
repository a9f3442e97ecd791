# Tests. Every folder under tests/ with a CMakeLists.txt is a test group; a group builds one
# Catch2 executable with mbk_add_catch_test() and each TEST_CASE becomes one ctest test.
find_package(Catch2 2.13 REQUIRED)
include(Catch)

add_library(mbk_test_support INTERFACE)
target_include_directories(mbk_test_support INTERFACE "${CMAKE_CURRENT_SOURCE_DIR}")
# Only paths that are the same in every checkout go on the compile line (ccache then shares the
# test objects between worktrees and build folders): the shared data folder is normalised by the
# top-level CMakeLists, and the CLI is located relative to the test executable (mbk_use_cli).
target_compile_definitions(mbk_test_support INTERFACE MBK_SHARED_DATA_DIR="${MBK_SHARED_DATA_DIR}")
target_link_libraries(mbk_test_support INTERFACE Catch2::Catch2WithMain)

# mbk_add_catch_test(NAME test_x SOURCES a.cpp b.cpp LIBS mbk::core [LABELS l1 l2])
function(mbk_add_catch_test)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_link_libraries(${ARG_NAME} PRIVATE mbk_test_support ${ARG_LIBS})
  mbk_target_options(${ARG_NAME})
  catch_discover_tests(${ARG_NAME}
    TEST_PREFIX "${ARG_NAME}: "
    PROPERTIES LABELS "${ARG_LABELS}" ENVIRONMENT "MBK_PROGRESS=0")
endfunction()

# mbk_use_cli(test_x): test_x runs the mbk executable (support/run_cli.hpp). MBK_CLI_PATH is the
# CLI's path relative to the test executable's folder (the same string in every build tree).
function(mbk_use_cli target)
  file(RELATIVE_PATH cli_relative "${CMAKE_CURRENT_BINARY_DIR}" "${PROJECT_BINARY_DIR}/bin/mbk")
  target_compile_definitions(${target} PRIVATE MBK_CLI_PATH="${cli_relative}")
  add_dependencies(${target} mbk_cli)
endfunction()

file(GLOB MBK_TEST_GROUPS LIST_DIRECTORIES true CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*")
list(SORT MBK_TEST_GROUPS)
foreach(group IN LISTS MBK_TEST_GROUPS)
  if(IS_DIRECTORY "${group}" AND EXISTS "${group}/CMakeLists.txt")
    add_subdirectory("${group}")
  endif()
endforeach()

# No test case name may contain ';' (see check_test_names.cmake).
add_test(NAME test_case_names_without_semicolon
  COMMAND "${CMAKE_COMMAND}" "-DTESTS_DIR=${CMAKE_CURRENT_SOURCE_DIR}" -P "${CMAKE_CURRENT_SOURCE_DIR}/check_test_names.cmake")
