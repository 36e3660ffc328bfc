find_package(doctest REQUIRED)
include(doctest)

# The suite in families, one folder and one executable each, every test case its own ctest test
# labelled with its family: `ctest -L ops`, `ctest -LE slow`. A new tests/<family>/test_*.cpp
# needs no edit here.
#   ops      every op's kernel cases and error messages, the harness and the dispatch builder
#   runtime  graph, memory plans, allocator, device, weights, image files, evaluation
#   models   the networks against the PyTorch goldens, run-to-run and thread-count determinism
#   cli      the cogstereo command as a user runs it
#   conformance  the conformance suite's cases, runner and reports, and its self-tests (faults
#            injected into cogstereo conformance: a flipped bit, a crash, a hang)
#   python   the PyTorch reference, converter and training code (weights/tests/)
# slow marks the families whose cases take seconds each (models, cli) and the long Python files.

# Test code is built at -O1 whatever the build type: doctest's expanded assertions make -O3 cost
# half as much again of the build (6.5 s against 4.3 s for tests/cli/test_bench.cpp), and the
# heavy work the tests wait for (the drivers, the library's CPU references) is not in them.
set(COGSTEREO_TEST_OPTIMIZE -O1)

# The doctest main with the shared validation-enabled Context (main.cpp), in every family.
add_library(cogstereo_test_main OBJECT main.cpp)
target_compile_options(cogstereo_test_main PRIVATE ${COGSTEREO_TEST_OPTIMIZE})
target_link_libraries(cogstereo_test_main PUBLIC cogstereo doctest::doctest)
target_include_directories(cogstereo_test_main PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/runtime
                                                     ${CMAKE_BINARY_DIR}/shaders)

# Runs a fixed graph and writes its output bits, for the LP_NUM_THREADS comparison. It links the
# core library alone, so it also shows that the core needs no OpenCV.
add_executable(graph_digest tools/graph_digest.cpp)
target_link_libraries(graph_digest PRIVATE cogstereo)

# Seeded weights from a golden's key list, for scripts/output_digests.sh.
add_executable(seeded_weights tools/seeded_weights.cpp)
target_link_libraries(seeded_weights PRIVATE cogstereo)

# The runtime tests of cogstereo_tools, and those that take OpenCV as their reference or write
# their input images with it: left out of a build without OpenCV (COGSTEREO_WITH_OPENCV=OFF).
set(runtime_tests_with_opencv test_colour_map.cpp test_cubic_resize.cpp test_eval_datasets.cpp
    test_eval_metrics.cpp test_image_decoders.cpp test_input_fuzz.cpp test_io_formats.cpp test_sgbm.cpp)

# cogstereo_test_family(family labels [SOURCES extra...] [WITH_OPENCV test files...] [OPENCV])
# Only the families marked OPENCV (runtime, cli) link cogstereo_tools and OpenCV, so an OpenCV
# header in an op, model or conformance test fails the build that CI runs, as it would fail the
# build without OpenCV that scripts/gpu_check.sh makes.
function(cogstereo_test_family family labels)
  cmake_parse_arguments(PARSE_ARGV 2 arg "OPENCV" "" "SOURCES;WITH_OPENCV")
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${family}/test_*.cpp)
  if(NOT COGSTEREO_WITH_OPENCV)
    list(TRANSFORM arg_WITH_OPENCV PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/${family}/)
    list(REMOVE_ITEM sources ${arg_WITH_OPENCV})
  endif()
  set(target cogstereo_${family}_tests)
  add_executable(${target} ${sources} ${arg_SOURCES})
  target_link_libraries(${target} PRIVATE cogstereo_test_main cogstereo)
  if(arg_OPENCV AND COGSTEREO_WITH_OPENCV)
    # OpenCV writes the test images (PNG at 8 and 16 bit, JPEG, masks) that the readers take, and
    # is what the core library's own image readers and cubic resize are compared with.
    target_link_libraries(${target} PRIVATE cogstereo_tools ${OpenCV_LIBS})
  endif()
  # The references in the tests must round like lavapipe: no fused multiply-add.
  target_compile_options(${target} PRIVATE ${COGSTEREO_WARNINGS} ${COGSTEREO_FP} ${COGSTEREO_TEST_OPTIMIZE})
  cogstereo_precompile(${target} <doctest/doctest.h>)
  target_compile_definitions(${target} PRIVATE GRAPH_DIGEST_PATH="$<TARGET_FILE:graph_digest>"
                                               COGSTEREO_TEST_DATA="${CMAKE_SOURCE_DIR}/tests/data"
                                               COGSTEREO_CLI_PATH="$<TARGET_FILE:cogstereo_cli>"
                                               COGSTEREO_TEST_BUNDLED_WEIGHTS="${CMAKE_SOURCE_DIR}/weights/bundled/cogstereo-demo.safetensors")
  # All run with the validation layer on; a test fails on any validation message (main.cpp).
  doctest_discover_tests(${target} PROPERTIES ENVIRONMENT "COGSTEREO_CACHE_DIR=${CMAKE_BINARY_DIR}/test-cache")
  # doctest's discovery ends every test's properties with its own (empty) LABELS, so the family's
  # labels are set by a file ctest includes after the discovered tests.
  set(label_file ${CMAKE_CURRENT_BINARY_DIR}/${target}_labels.cmake)
  file(WRITE ${label_file} "foreach(t IN LISTS ${target}_TESTS)\n"
                           "  set_tests_properties(\"\${t}\" PROPERTIES LABELS \"${labels}\")\n"
                           "endforeach()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${label_file})
endfunction()

cogstereo_test_family(ops "ops")
cogstereo_test_family(runtime "runtime" OPENCV WITH_OPENCV ${runtime_tests_with_opencv})
cogstereo_test_family(models "models;slow")
# What each family's tests run besides themselves: the determinism tests graph_digest, the command
# and conformance tests the cogstereo command. The op and runtime families need neither, so the
# sanitizer pass of scripts/test.sh builds no command.
add_dependencies(cogstereo_models_tests graph_digest)
# The cli family is the command as a user runs it, stereo and eval above all: it needs OpenCV.
if(COGSTEREO_WITH_OPENCV)
  # The command's progress bar and shard parser are not in the library; their tests compile them
  # in. The bench tests check cogstereo_bench's statistics and reports directly.
  cogstereo_test_family(cli "cli;slow" OPENCV SOURCES ${CMAKE_SOURCE_DIR}/runtime/cli/progress_bar.cpp
                         ${CMAKE_SOURCE_DIR}/runtime/cli/shard.cpp)
  target_link_libraries(cogstereo_cli_tests PRIVATE cogstereo_bench)
  add_dependencies(cogstereo_cli_tests cogstereo_cli)
endif()
cogstereo_test_family(conformance "conformance;slow")
add_dependencies(cogstereo_conformance_tests cogstereo_cli)
target_link_libraries(cogstereo_conformance_tests PRIVATE cogstereo_conformance)

# The Python side (weights/): reference models, converter, LU-KSS reference. Debian's
# interpreter, which has python3-torch; each test file is one ctest test.
set(slow_python_tests test_train test_dav2_reference test_convert test_igev_reference)
file(GLOB python_tests CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/weights/tests/test_*.py)
foreach(test_file IN LISTS python_tests)
  get_filename_component(test_name ${test_file} NAME_WE)
  add_test(NAME python.${test_name}
           COMMAND /usr/bin/python3 -m unittest -v weights/tests/${test_name}.py
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set(labels python)
  if(test_name IN_LIST slow_python_tests)
    list(APPEND labels slow)
  endif()
  set_tests_properties(python.${test_name} PROPERTIES LABELS "${labels}")
endforeach()

# The Python module (runtime/python/module.cpp) under pytest, from the build tree; each test file
# is one ctest test. test_motorcycle runs the bundled weights on the full sample pair.
if(COGSTEREO_BUILD_PYTHON)
  file(GLOB module_tests CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/python/test_*.py)
  foreach(test_file IN LISTS module_tests)
    get_filename_component(test_name ${test_file} NAME_WE)
    add_test(NAME module.${test_name}
             COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${test_file}
             WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}/tests/python)
    set(labels python)
    if(test_name STREQUAL "test_motorcycle")
      list(APPEND labels slow)
    endif()
    set_tests_properties(module.${test_name} PROPERTIES LABELS "${labels}" ENVIRONMENT
      "PYTHONPATH=${CMAKE_BINARY_DIR}/python;COGSTEREO_CLI=$<TARGET_FILE:cogstereo_cli>;\
COGSTEREO_SEEDED_WEIGHTS=$<TARGET_FILE:seeded_weights>;COGSTEREO_TEST_DATA=${CMAKE_SOURCE_DIR}/tests/data;\
COGSTEREO_SOURCE_DIR=${CMAKE_SOURCE_DIR};COGSTEREO_CACHE_DIR=${CMAKE_BINARY_DIR}/test-cache;\
COGSTEREO_BUNDLED_WEIGHTS=${CMAKE_SOURCE_DIR}/weights/bundled/cogstereo-demo.safetensors")
  endforeach()
endif()

# The installed package (cmake/Install.cmake) as another project uses it: examples/consumer built
# against a fresh prefix, through find_package and through pkg-config.
add_test(NAME "an installed prefix builds and runs examples/consumer through CMake and pkg-config"
         COMMAND bash ${CMAKE_SOURCE_DIR}/scripts/check_install.sh ${CMAKE_BINARY_DIR})
set_tests_properties("an installed prefix builds and runs examples/consumer through CMake and pkg-config"
                     PROPERTIES LABELS "install;slow")

# Clusters (docs/cluster.md): the Kubernetes examples' fields, in every run; and the Slurm job
# array on a single-node Slurm the test starts and stops (tests/cluster/local_slurm.sh), label
# "slurm", which scripts/test.sh leaves out: it needs scripts/setup.sh --slurm, root and a
# minute or two.
add_test(NAME cluster.kubernetes_manifests COMMAND /usr/bin/python3 -m unittest -v tests/cluster/test_kubernetes_manifests.py
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
set_tests_properties(cluster.kubernetes_manifests PROPERTIES LABELS "cluster")
add_test(NAME cluster.local_slurm COMMAND bash ${CMAKE_SOURCE_DIR}/tests/cluster/local_slurm.sh ${CMAKE_BINARY_DIR})
set_tests_properties(cluster.local_slurm PROPERTIES LABELS "cluster;slurm" TIMEOUT 900)
