find_package(doctest REQUIRED)
include(doctest)

# Every tests/test_*.cpp: a new test file needs no edit here.
file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(cogstereo_tests
  main.cpp
  ${test_sources}
  # The command's progress bar is not in the library; its test compiles it in.
  ${CMAKE_SOURCE_DIR}/runtime/cli/progress_bar.cpp
)
# OpenCV writes the test images (PNG at 8 and 16 bit, JPEG, masks) that the readers take, and is
# what the core library's own image readers and cubic resize are compared with.
target_link_libraries(cogstereo_tests PRIVATE cogstereo cogstereo_tools doctest::doctest ${OpenCV_LIBS})
target_include_directories(cogstereo_tests PRIVATE ${CMAKE_SOURCE_DIR}/runtime ${CMAKE_BINARY_DIR}/shaders)
# The references in the tests must round like lavapipe: no fused multiply-add.
target_compile_options(cogstereo_tests PRIVATE ${COGSTEREO_WARNINGS} ${COGSTEREO_FP})

# Runs a fixed graph and writes its output bits, for the LP_NUM_THREADS comparison. It links the
# core library alone, so it also shows that the core needs no OpenCV.
add_executable(graph_digest tools/graph_digest.cpp)
target_link_libraries(graph_digest PRIVATE cogstereo)
target_compile_definitions(cogstereo_tests PRIVATE GRAPH_DIGEST_PATH="$<TARGET_FILE:graph_digest>"
                                                  COGSTEREO_TEST_DATA="${CMAKE_SOURCE_DIR}/tests/data"
                                                  COGSTEREO_CLI_PATH="$<TARGET_FILE:cogstereo_cli>"
                                                  COGSTEREO_TEST_BUNDLED_WEIGHTS="${CMAKE_SOURCE_DIR}/weights/bundled/cogstereo-demo.safetensors")
add_dependencies(cogstereo_tests graph_digest cogstereo_cli)

# Seeded weights from a golden's key list, for scripts/output_digests.sh.
add_executable(seeded_weights tools/seeded_weights.cpp)
target_link_libraries(seeded_weights PRIVATE cogstereo)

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
