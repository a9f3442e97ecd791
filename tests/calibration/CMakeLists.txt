mbk_add_catch_test(NAME test_calibration SOURCES test_chessboard.cpp test_bundle_adjustment.cpp LIBS mbk::io LABELS calibration)
