# Triangulation and its linear algebra: one executable; the OpenCV comparison joins it when that
# component exists.
set(sources test_null_vector_solvers.cpp test_weighted_dlt.cpp test_robust_triangulation.cpp)
set(libs mbk::core)
if(TARGET mbk::opencv)
  list(APPEND sources test_opencv_triangulation.cpp)
  list(APPEND libs mbk::opencv)
endif()
mbk_add_catch_test(NAME test_triangulation SOURCES ${sources} LIBS ${libs} LABELS triangulation)
