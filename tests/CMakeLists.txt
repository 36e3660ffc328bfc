find_package(doctest REQUIRED)
include(doctest)

add_executable(cogstereo_tests
  main.cpp
  test_device.cpp
  test_allocator.cpp
  test_memory_plan.cpp
  test_elementwise.cpp
  test_conv2d.cpp
  test_conv2d_winograd.cpp
  test_attention.cpp
  test_linear.cpp
  test_layer_norm.cpp
  test_instance_norm.cpp
  test_concat.cpp
  test_conv_transpose2d.cpp
  test_conv3d.cpp
  test_resize.cpp
  test_tokens.cpp
  test_avg_pool.cpp
  test_gru_gates.cpp
  test_context_upsample.cpp
  test_pad_crop.cpp
  test_reshape.cpp
  test_gwc_volume.cpp
  test_disparity_regression.cpp
  test_all_pairs_correlation.cpp
  test_geometry_lookup.cpp
  test_lukss.cpp
  test_igev_stereo_ops_goldens.cpp
  test_graph.cpp
  test_errors.cpp
  test_determinism.cpp
  test_pipeline_cache.cpp
  test_weights.cpp
  test_goldens.cpp
  test_dav2_host.cpp
  test_dav2_model.cpp
  test_igev_model.cpp
  test_cogstereo_model.cpp
  test_cli.cpp
  test_io_formats.cpp
  test_eval_metrics.cpp
  test_sgbm.cpp
  test_eval_datasets.cpp
  test_cli_outputs.cpp
  test_progress_bar.cpp
  # The command's progress bar is not in the library; its test compiles it in.
  ${CMAKE_SOURCE_DIR}/runtime/cli/progress_bar.cpp
)
# OpenCV writes the test images (PNG at 8 and 16 bit, JPEG, masks) that the readers take.
target_link_libraries(cogstereo_tests PRIVATE cogstereo doctest::doctest ${OpenCV_LIBS})
target_include_directories(cogstereo_tests PRIVATE ${CMAKE_SOURCE_DIR}/runtime)
# The references in the tests must round like lavapipe: no fused multiply-add.
target_compile_options(cogstereo_tests PRIVATE ${COGSTEREO_WARNINGS} ${COGSTEREO_FP})

# Runs a fixed graph and writes its output bits, for the LP_NUM_THREADS comparison.
add_executable(graph_digest tools/graph_digest.cpp)
target_link_libraries(graph_digest PRIVATE cogstereo)
target_compile_definitions(cogstereo_tests PRIVATE GRAPH_DIGEST_PATH="$<TARGET_FILE:graph_digest>"
                                                  COGSTEREO_TEST_DATA="${CMAKE_SOURCE_DIR}/tests/data"
                                                  COGSTEREO_CLI_PATH="$<TARGET_FILE:cogstereo_cli>"
                                                  COGSTEREO_TEST_BUNDLED_WEIGHTS="${CMAKE_SOURCE_DIR}/weights/bundled/cogstereo-demo.safetensors")
add_dependencies(cogstereo_tests graph_digest cogstereo_cli)

# Every test case is its own ctest test; all of them run with the validation layer on, and
# a test fails on any validation message (see main.cpp).
doctest_discover_tests(cogstereo_tests PROPERTIES ENVIRONMENT "COGSTEREO_CACHE_DIR=${CMAKE_BINARY_DIR}/test-cache")

# The Python side (weights/): reference models, converter, LU-KSS reference. Debian's
# interpreter, which has python3-torch; each test file is one ctest test.
file(GLOB python_tests CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/weights/tests/test_*.py)
foreach(test_file IN LISTS python_tests)
  get_filename_component(test_name ${test_file} NAME_WE)
  add_test(NAME python.${test_name}
           COMMAND /usr/bin/python3 -m unittest -v weights/tests/${test_name}.py
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(python.${test_name} PROPERTIES LABELS python)
endforeach()
