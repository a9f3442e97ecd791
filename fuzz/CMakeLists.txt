# libFuzzer targets, one per parser: fuzz_<format>.cpp -> executable fuzz_<format> (preset `fuzz`:
# clang with -fsanitize=fuzzer,address,undefined). scripts/fuzz.sh seeds and runs them.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "MBK_BUILD_FUZZ needs clang with libFuzzer: use `cmake --preset fuzz`")
endif()
file(GLOB MBK_FUZZ_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp")
foreach(src IN LISTS MBK_FUZZ_SOURCES)
  get_filename_component(name "${src}" NAME_WE)
  add_executable(${name} "${src}")
  target_link_libraries(${name} PRIVATE mbk::io)
  target_include_directories(${name} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
  mbk_target_options(${name})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
                                          -fno-omit-frame-pointer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
