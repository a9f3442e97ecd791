# File formats of mbk::io (issue 3): NPY / NPZ, TRC, MOT / STO, OpenPose JSON and Pose2Sim trials.
mbk_add_catch_test(NAME test_formats
  SOURCES test_npy.cpp test_trc.cpp test_storage_file.cpp test_text_repr.cpp test_openpose.cpp test_fuzz_regressions.cpp
  LIBS mbk::io LABELS formats)
target_include_directories(test_formats PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}" "${PROJECT_SOURCE_DIR}/tests")
