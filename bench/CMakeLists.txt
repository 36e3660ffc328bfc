add_executable(cogstereo-bench-kernels kernel_bench.cpp)
target_link_libraries(cogstereo-bench-kernels PRIVATE cogstereo)
target_compile_options(cogstereo-bench-kernels PRIVATE ${COGSTEREO_WARNINGS})

add_executable(cogstereo-bench-dav2 dav2_bench.cpp)
target_link_libraries(cogstereo-bench-dav2 PRIVATE cogstereo)
target_compile_options(cogstereo-bench-dav2 PRIVATE ${COGSTEREO_WARNINGS})

add_executable(cogstereo-bench-stereo stereo_bench.cpp)
target_link_libraries(cogstereo-bench-stereo PRIVATE cogstereo)
target_compile_options(cogstereo-bench-stereo PRIVATE ${COGSTEREO_WARNINGS})
