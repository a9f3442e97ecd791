if(NOT TARGET mbk::ceres)
  return()
endif()
mbk_add_catch_test(NAME test_ceres SOURCES test_reprojection_cost.cpp test_mesh_jet.cpp test_body_jet.cpp test_ik_ceres.cpp test_bundle_adjustment_ceres.cpp LIBS mbk::ceres mbk::io LABELS ceres)
