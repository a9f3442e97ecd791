if(NOT TARGET mbk_cli)
  return()
endif()
mbk_add_catch_test(NAME test_cli
  SOURCES
    test_cli_basics.cpp
    test_cli_calib.cpp
    test_cli_filter.cpp
    test_cli_filter_smoothers.cpp
    test_cli_anthropometry.cpp
    test_cli_kinetics.cpp
    test_cli_ik.cpp
    test_cli_triangulate.cpp
    test_cli_calib_images.cpp
    test_cli_calib_refine.cpp
    test_cli_body.cpp
    test_cli_pipeline.cpp
    test_pipeline_outliers.cpp
    test_pipeline_weights.cpp
    test_cli_report_browser.cpp
  LIBS mbk::io LABELS cli)
mbk_use_cli(test_cli)
if(TARGET mbk::opencv)
  # The image-calibration tests render their own board photographs.
  target_link_libraries(test_cli PRIVATE mbk::opencv)
  target_compile_definitions(test_cli PRIVATE MBK_HAVE_OPENCV=1)
endif()
# test_pipeline_outliers.cpp tests a pipeline stage's header directly (header-only, mbk headers only).
target_include_directories(test_cli PRIVATE "${PROJECT_SOURCE_DIR}/examples/cli")
