mbk_add_catch_test(NAME test_filter SOURCES test_butterworth.cpp test_filtfilt.cpp test_smoothers.cpp test_residual_analysis.cpp LIBS mbk::core LABELS filter)
