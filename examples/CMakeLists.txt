# Tests registered here (the kernel examples) need testing enabled before the top level's
# enable_testing(), which comes after add_subdirectory(examples).
if(MBK_BUILD_TESTS)
  enable_testing()
endif()
add_subdirectory(cli)
add_subdirectory(kernels)
