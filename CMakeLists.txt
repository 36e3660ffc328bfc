cmake_minimum_required(VERSION 3.25)
project(CogStereoVK VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(COGSTEREO_BUILD_TESTS "Build the doctest suite" ON)
option(COGSTEREO_BUILD_TOOLS "Build the cogstereo command (and cogstereo_tools with OpenCV)" ON)
# Without OpenCV the command keeps devices, graph-demo, conformance and bench, and the tests keep
# every op and model test and the runtime tests of the core library: what scripts/gpu_check.sh
# builds on a GPU machine that has no OpenCV (README, On a GPU).
option(COGSTEREO_WITH_OPENCV "Build cogstereo_tools and the commands and tests that need OpenCV" ON)

find_package(Vulkan REQUIRED)
find_package(Threads REQUIRED)
# stb_image (header only; Debian's libstb-dev puts it in /usr/include/stb).
find_path(STB_INCLUDE_DIR stb_image.h PATH_SUFFIXES stb REQUIRED)

include(GNUInstallDirs)
include(cmake/Shaders.cmake)
cogstereo_probe_shader_features()
cogstereo_embed_shaders(cogstereo_shaders ${CMAKE_CURRENT_SOURCE_DIR}/shaders)

include(cmake/CompilerFlags.cmake)
include(cmake/PrecompiledHeaders.cmake)

# Each op's files (runtime/ops/<op>.cpp, <op>_ref.cpp, <op>_cases.cpp): adding an op edits no
# build file.
file(GLOB op_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/runtime/ops/*.cpp)

# cogstereo, the core library: what an application links to run a network. Vulkan context,
# graph, ops, weights, models, and image files (PNG, JPEG, BMP through stb_image; PGM/PPM, PFM,
# calibration and PLY through our own code). It needs no OpenCV: its targets get no OpenCV
# include path or library, so an OpenCV include or call here fails to build, and graph_digest
# (tests/) links this library alone.
add_library(cogstereo
  runtime/vk/context.cpp
  runtime/vk/device_info.cpp
  runtime/vk/device_choice.cpp
  runtime/vk/device_profile.cpp
  runtime/vk/allocator.cpp
  runtime/vk/device_wait.cpp
  runtime/vk/memory_limit.cpp
  runtime/vk/pipeline.cpp
  runtime/vk/pipeline_cache.cpp
  runtime/vk/recorder.cpp
  runtime/vk/shader_interface.cpp
  runtime/vk/shader_registry.cpp
  runtime/vk/handles.cpp
  runtime/vk/logical_device.cpp
  runtime/vk/mesa_cache.cpp
  runtime/graph/tensor.cpp
  runtime/graph/graph.cpp
  runtime/graph/node_signature.cpp
  runtime/graph/memory_plan.cpp
  runtime/graph/constant_pool.cpp
  runtime/graph/device_memory.cpp
  runtime/graph/staged_upload.cpp
  runtime/graph/half_float.cpp
  runtime/graph/precision_plan.cpp
  runtime/graph/binding_limits.cpp
  runtime/graph/step_builder.cpp
  runtime/graph/compile_ahead.cpp
  runtime/graph/command_buffer_plan.cpp
  runtime/graph/recording.cpp
  runtime/graph/executor.cpp
  ${op_sources}
  runtime/weights/json.cpp
  runtime/weights/weight_store.cpp
  runtime/weights/batchnorm_fold.cpp
  runtime/weights/safetensors_writer.cpp
  runtime/weights/seeded_weights.cpp
  runtime/io/image_io.cpp
  runtime/io/bgr8_samples.cpp
  runtime/io/rgb_image.cpp
  runtime/io/stb_decode.cpp
  runtime/io/png_chunks.cpp
  runtime/io/jpeg_markers.cpp
  runtime/io/stb_image_impl.cpp
  runtime/io/pnm.cpp
  runtime/io/pfm.cpp
  runtime/io/calib.cpp
  runtime/io/point_cloud.cpp
  runtime/io/atomic_write.cpp
  runtime/models/cubic_resize.cpp
  runtime/models/dav2_host.cpp
  runtime/models/dav2.cpp
  runtime/models/config_fields.cpp
  runtime/models/weight_reader.cpp
  runtime/models/igev_builder.cpp
  runtime/models/igev_graph.cpp
  runtime/models/igev_config.cpp
  runtime/models/igev.cpp
  runtime/models/stereo_run.cpp
  runtime/models/stereo_input.cpp
  runtime/models/raft_stereo_graph.cpp
  runtime/models/raft_stereo_config.cpp
  runtime/models/raft_stereo.cpp
  runtime/models/cogstereo_config.cpp
  runtime/models/cogstereo_graph.cpp
  runtime/models/cogstereo_net.cpp
  runtime/runner/runner_checks.cpp
  runtime/runner/stereo_runner.cpp
  runtime/runner/mono_runner.cpp
  runtime/check/compare.cpp
  runtime/check/kernel_check.cpp
  runtime/check/kernel_cases.cpp
  runtime/check/dispatch_folding_cases.cpp
)
add_library(cogstereo::cogstereo ALIAS cogstereo)  # the name an installed package gives it
target_include_directories(cogstereo
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/runtime)
target_include_directories(cogstereo PRIVATE ${STB_INCLUDE_DIR})
target_link_libraries(cogstereo PUBLIC Vulkan::Vulkan PRIVATE cogstereo_shaders Threads::Threads)
target_compile_options(cogstereo PRIVATE ${COGSTEREO_WARNINGS} ${COGSTEREO_FP})
cogstereo_precompile(cogstereo)
target_compile_definitions(cogstereo PRIVATE COGSTEREO_VERSION="${PROJECT_VERSION}")

# cogstereo_conformance: the conformance suite's cases, worker processes and reports, which the
# cogstereo command runs (cogstereo conformance) and the tests check.
add_library(cogstereo_conformance STATIC
  runtime/conformance/status.cpp
  runtime/conformance/cases.cpp
  runtime/conformance/kernel_suite.cpp
  runtime/conformance/model_cases.cpp
  runtime/conformance/worker.cpp
  runtime/conformance/runner.cpp
  runtime/conformance/expectations.cpp
  runtime/conformance/session.cpp
  runtime/conformance/reports.cpp)
target_include_directories(cogstereo_conformance PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/runtime)
target_link_libraries(cogstereo_conformance PUBLIC cogstereo)
target_compile_options(cogstereo_conformance PRIVATE ${COGSTEREO_WARNINGS} ${COGSTEREO_FP})
cogstereo_precompile(cogstereo_conformance)

# cogstereo_bench: the cogstereo bench command's measurements and reports. Its JSON names the
# commit it was built from (cmake/GitCommit.cmake, rerun at every build).
set(git_commit_header ${CMAKE_BINARY_DIR}/generated/git_commit.hpp)
add_custom_target(cogstereo_git_commit
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_CURRENT_SOURCE_DIR} -DOUT=${git_commit_header}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/GitCommit.cmake
  BYPRODUCTS ${git_commit_header})
add_library(cogstereo_bench STATIC
  runtime/bench/stats.cpp
  runtime/bench/network.cpp
  runtime/bench/groups.cpp
  runtime/bench/json_out.cpp
  runtime/bench/model_bench.cpp
  runtime/bench/kernel_bench.cpp
  runtime/bench/peaks.cpp
  runtime/bench/roofline.cpp
  runtime/bench/report.cpp
  runtime/bench/kernel_report.cpp
  runtime/bench/compare.cpp
  runtime/bench/soak.cpp)
add_dependencies(cogstereo_bench cogstereo_git_commit cogstereo)
target_include_directories(cogstereo_bench PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/runtime
                           PRIVATE ${CMAKE_BINARY_DIR}/generated ${CMAKE_BINARY_DIR}/shaders)
target_link_libraries(cogstereo_bench PUBLIC cogstereo)
target_compile_options(cogstereo_bench PRIVATE ${COGSTEREO_WARNINGS})
cogstereo_precompile(cogstereo_bench)

if(COGSTEREO_BUILD_TOOLS AND COGSTEREO_WITH_OPENCV)
  find_package(OpenCV COMPONENTS core imgproc imgcodecs calib3d)
  if(NOT OpenCV_FOUND)
    message(FATAL_ERROR "OpenCV (core, imgproc, imgcodecs, calib3d) was not found: install libopencv-dev "
                        "(scripts/setup.sh), or configure with -DCOGSTEREO_WITH_OPENCV=OFF for a command "
                        "without stereo, mono, eval and demo")
  endif()

  # cogstereo_tools: what the command line, tests and benchmark scripts add on top, with OpenCV.
  # Evaluation (metrics, benchmark layouts, ground truth, reports), OpenCV's StereoSGBM baseline,
  # and the PNG outputs (KITTI 16-bit disparity, colour-mapped maps) written by OpenCV's encoder.
  add_library(cogstereo_tools
    runtime/eval/metrics.cpp
    runtime/eval/datasets.cpp
    runtime/eval/ground_truth.cpp
    runtime/eval/report.cpp
    runtime/eval/shards.cpp
    runtime/eval/sgbm.cpp
    runtime/disparity_png/kitti_png.cpp
    runtime/disparity_png/opencv_read.cpp
    runtime/disparity_png/color_png.cpp
    runtime/disparity_png/colour_map.cpp
    runtime/disparity_png/picture.cpp
    runtime/disparity_png/panel.cpp
  )
  target_link_libraries(cogstereo_tools PUBLIC cogstereo PRIVATE ${OpenCV_LIBS})
  target_include_directories(cogstereo_tools PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/runtime)
  target_compile_options(cogstereo_tools PRIVATE ${COGSTEREO_WARNINGS} ${COGSTEREO_FP})
  cogstereo_precompile(cogstereo_tools)
endif()

if(COGSTEREO_BUILD_TOOLS)
  # The cogstereo command: the core library, and the tools for the commands that read and write
  # pictures and evaluate (stereo, mono, eval, demo), which a build without OpenCV lacks.
  set(cli_sources
    runtime/cli/main.cpp
    runtime/cli/args.cpp
    runtime/cli/devices_command.cpp
    runtime/cli/graph_demo_command.cpp
    runtime/cli/progress_bar.cpp
    runtime/cli/conformance_command.cpp
    runtime/cli/bench_command.cpp)
  if(COGSTEREO_WITH_OPENCV)
    list(APPEND cli_sources
      runtime/cli/mono_command.cpp
      runtime/cli/stereo_command.cpp
      runtime/cli/stereo_model.cpp
      runtime/cli/stereo_pairs.cpp
      runtime/cli/shard.cpp
      runtime/cli/batch_results.cpp
      runtime/cli/run_timings.cpp
      runtime/cli/eval_command.cpp
      runtime/cli/demo_command.cpp)
  endif()
  add_executable(cogstereo_cli ${cli_sources})
  set_target_properties(cogstereo_cli PROPERTIES OUTPUT_NAME cogstereo)
  # The demo's defaults: the sample pair scripts/demo.sh lays out, and the bundled weights.
  target_compile_definitions(cogstereo_cli PRIVATE
    COGSTEREO_SAMPLE_DIR="${CMAKE_BINARY_DIR}/samples/motorcycle"
    COGSTEREO_BUNDLED_WEIGHTS="${CMAKE_SOURCE_DIR}/weights/bundled/cogstereo-demo.safetensors"
    COGSTEREO_GOLDEN_DIR="${CMAKE_SOURCE_DIR}/tests/data"
    COGSTEREO_WITH_OPENCV=$<BOOL:${COGSTEREO_WITH_OPENCV}>)
  target_link_libraries(cogstereo_cli PRIVATE cogstereo cogstereo_conformance cogstereo_bench
                                              $<TARGET_NAME_IF_EXISTS:cogstereo_tools>)
  target_include_directories(cogstereo_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/runtime ${CMAKE_BINARY_DIR}/shaders)
  target_compile_options(cogstereo_cli PRIVATE ${COGSTEREO_WARNINGS})
  cogstereo_precompile(cogstereo_cli)
endif()

include(cmake/Python.cmake)
include(cmake/Install.cmake)

if(COGSTEREO_BUILD_TESTS)
  if(NOT COGSTEREO_BUILD_TOOLS)
    message(FATAL_ERROR "the tests run the cogstereo command: COGSTEREO_BUILD_TESTS=ON needs COGSTEREO_BUILD_TOOLS=ON")
  endif()
  enable_testing()
  add_subdirectory(tests)
endif()
