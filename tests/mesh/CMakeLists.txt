mbk_add_catch_test(NAME test_mesh SOURCES test_mass_properties.cpp test_slice_split.cpp test_subdivision.cpp LIBS mbk::core LABELS mesh)
