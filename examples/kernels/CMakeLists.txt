# Kernel examples: one small program per kernel (README.md, "Using the library"), each built as
# its own executable and run as a ctest test (label `examples`): it prints a short result and
# exits non-zero when its self-check fails. All of them use mbk::core only.
file(GLOB MBK_KERNEL_EXAMPLES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
foreach(source IN LISTS MBK_KERNEL_EXAMPLES)
  get_filename_component(name "${source}" NAME_WE)
  add_executable(example_${name} "${source}")
  target_link_libraries(example_${name} PRIVATE mbk::core)
  mbk_target_options(example_${name})
  if(MBK_BUILD_TESTS)
    add_test(NAME "example: ${name}" COMMAND example_${name})
    set_tests_properties("example: ${name}" PROPERTIES LABELS examples)
  endif()
endforeach()
