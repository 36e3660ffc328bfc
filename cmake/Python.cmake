# The Python module `cogstereo` (runtime/python/module.cpp, pybind11): the core library linked in,
# built as build/python/cogstereo.<abi>.so (PYTHONPATH=build/python imports it) and installed to
# <prefix>/lib/python3/dist-packages, Debian's layout: /usr/local and /usr are on its path.
option(COGSTEREO_BUILD_PYTHON "Build the Python module (pybind11-dev, python3-dev)" ON)
if(COGSTEREO_BUILD_PYTHON)
  # Debian's interpreter, which has python3-numpy; a pyenv python3 earlier on PATH has not.
  if(NOT Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python 3 COMPONENTS Interpreter Development.Module REQUIRED)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 2.10 CONFIG REQUIRED)
  # NO_EXTRAS: no link-time optimisation, which would make this link the slowest of the build.
  pybind11_add_module(cogstereo_python NO_EXTRAS runtime/python/module.cpp)
  set_target_properties(cogstereo_python PROPERTIES OUTPUT_NAME cogstereo
                                                    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
  target_link_libraries(cogstereo_python PRIVATE cogstereo)
  target_compile_options(cogstereo_python PRIVATE ${COGSTEREO_WARNINGS})
  target_compile_definitions(cogstereo_python PRIVATE COGSTEREO_VERSION="${PROJECT_VERSION}")
  set(COGSTEREO_PYTHON_DIR lib/python3/dist-packages CACHE STRING "where cmake --install puts the Python module")
  install(TARGETS cogstereo_python LIBRARY DESTINATION ${COGSTEREO_PYTHON_DIR})
endif()
