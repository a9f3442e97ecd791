mbk_add_catch_test(NAME test_body SOURCES test_proportions.cpp test_forward.cpp test_jacobians.cpp test_procedural_body.cpp test_fit.cpp test_fit_2d.cpp test_silhouette_fit.cpp test_kinematic_pose.cpp LIBS mbk::core LABELS body)
# Its own executable: EIGEN_RUNTIME_NO_MALLOC and a throwing eigen_assert must hold for every
# translation unit that instantiates Eigen (one definition rule).
mbk_add_catch_test(NAME test_body_allocation SOURCES test_no_allocation.cpp LIBS mbk::core LABELS body)
# Body models read from files (MakeHuman from ../shared/data, SMPL-family .npz).
mbk_add_catch_test(NAME test_body_files SOURCES test_makehuman.cpp test_smpl_npz.cpp LIBS mbk::io LABELS body)
