# Warning, floating-point and sanitizer flags for every target of ours, each given only to the
# compilers that take it. Tested with Debian 12's GCC 12 and Clang 14 (README, "Compilers").

option(COGSTEREO_WERROR "Treat compiler warnings as errors" OFF)
set(COGSTEREO_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined")

set(COGSTEREO_WARNINGS -Wall -Wextra -Wpedantic -Wno-missing-field-initializers)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # GCC 12 reports false positives inside std::string's operator+ (GCC bug 105329).
  list(APPEND COGSTEREO_WARNINGS -Wno-restrict)
endif()
if(COGSTEREO_WERROR)
  list(APPEND COGSTEREO_WARNINGS -Werror)
endif()

# -ffp-contract=off: the C++ references must round a*b+c twice, as lavapipe does, so that
# exact comparisons against the shaders are meaningful (docs/design.md §2). GCC and Clang both
# fuse by default (GCC across statements, Clang within one expression).
set(COGSTEREO_FP -ffp-contract=off)

if(COGSTEREO_SANITIZE)
  # No recovery: a report ends the process, so the test that caused it fails.
  add_compile_options(-fsanitize=${COGSTEREO_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${COGSTEREO_SANITIZE})
endif()
