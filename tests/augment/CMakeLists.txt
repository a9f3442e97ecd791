mbk_add_catch_test(NAME test_augment SOURCES test_augment_core.cpp test_model_folder.cpp LIBS mbk::io LABELS augment)
