mbk_add_catch_test(NAME test_augment SOURCES test_augment_core.cpp LIBS mbk::core LABELS augment)
