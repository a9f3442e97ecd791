if(NOT TARGET mbk::opencv)
  return()
endif()
mbk_add_catch_test(NAME test_opencv
  SOURCES test_opencv_camera.cpp test_calibration_synthetic.cpp test_calibration_real.cpp test_charuco.cpp
  LIBS mbk::opencv mbk::io LABELS opencv)
