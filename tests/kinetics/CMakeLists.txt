mbk_add_catch_test(NAME test_kinetics
  SOURCES test_segment_parameters.cpp test_workload.cpp test_motion_loads.cpp test_derivatives.cpp test_inverse_dynamics.cpp test_opensim_id.cpp test_ground_reaction.cpp test_builtin_dynamics.cpp
  LIBS mbk::io LABELS kinetics)
