# A project that uses an installed CogStereo-VK: find_package, link cogstereo::cogstereo, run.
#   cmake --install build --prefix /opt/cogstereo
#   cmake -S examples/consumer -B consumer-build -DCMAKE_PREFIX_PATH=/opt/cogstereo
#   cmake --build consumer-build && consumer-build/consumer
cmake_minimum_required(VERSION 3.25)
project(CogStereoConsumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(cogstereo 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE cogstereo::cogstereo)
