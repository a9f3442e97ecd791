mbk_add_catch_test(NAME test_nn SOURCES test_nn_layers.cpp test_nn_sequential.cpp LIBS mbk::core LABELS nn)
# Every translation unit of test_nn sees Eigen with runtime allocation checks and a throwing
# eigen_assert (eigen_checked.hpp), so the "no allocation in the time loop" test can fail in
# Release builds too, and so that one definition of eigen_assert holds across the executable.
target_compile_options(test_nn PRIVATE -include "${CMAKE_CURRENT_SOURCE_DIR}/eigen_checked.hpp")
