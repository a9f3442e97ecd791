mbk_add_catch_test(NAME test_augment SOURCES test_augment_core.cpp test_model_folder.cpp test_opencap.cpp
                   LIBS mbk::io LABELS augment)

# The real OpenCap v0.3 augmenter (../shared/data, Apache-2.0) is converted into the build folder
# with tools/keras_to_mbk.py, never copied into the repository. It needs Debian's python3 with
# h5py and numpy (scripts/install-deps.sh); without them, or without the shared data, the tests
# that use the converted models skip with a message.
set(MBK_PYTHON "/usr/bin/python3" CACHE FILEPATH "Python with h5py and numpy, for tools/keras_to_mbk.py")
set(keras_dir "${MBK_SHARED_DATA_DIR}/opencap-augmenter/keras")
set(models_dir "${CMAKE_CURRENT_BINARY_DIR}/opencap-v0.3")
set(have_h5py 1)
if(EXISTS "${MBK_PYTHON}")
  execute_process(COMMAND "${MBK_PYTHON}" -c "import h5py, numpy" RESULT_VARIABLE have_h5py OUTPUT_QUIET ERROR_QUIET)
endif()
if(have_h5py EQUAL 0 AND EXISTS "${keras_dir}/v0.3_lower/model.json" AND EXISTS "${keras_dir}/v0.3_upper/model.json")
  set(outputs "")
  foreach(body lower upper)
    add_custom_command(
      OUTPUT "${models_dir}/${body}/model.json" "${models_dir}/${body}/augmenter.json"
      COMMAND "${MBK_PYTHON}" "${PROJECT_SOURCE_DIR}/tools/keras_to_mbk.py" "${keras_dir}/v0.3_${body}" "${models_dir}/${body}"
      DEPENDS "${PROJECT_SOURCE_DIR}/tools/keras_to_mbk.py" "${keras_dir}/v0.3_${body}/model.json"
              "${keras_dir}/v0.3_${body}/weights.h5"
      COMMENT "Converting the OpenCap v0.3 ${body}-body augmenter to an mbk model folder"
      VERBATIM)
    list(APPEND outputs "${models_dir}/${body}/model.json")
  endforeach()
  add_custom_target(mbk_opencap_models DEPENDS ${outputs})
  add_dependencies(test_augment mbk_opencap_models)
  target_compile_definitions(test_augment PRIVATE MBK_OPENCAP_MODELS_DIR="${models_dir}")
else()
  message(STATUS "mbk: ${MBK_PYTHON} with h5py + numpy, or the shared OpenCap models, not found: "
                 "the OpenCap augmenter tests will skip")
endif()

# `mbk augment` end to end (the command's tests compile only when the CLI is built).
if(TARGET mbk_cli)
  mbk_use_cli(test_augment)
endif()
