# Precompiled headers: the standard headers nearly every file includes, parsed once per target
# instead of once per file. Parsing them was about half of a library file's compile time (1.9 s
# of 3.4 s for runtime/ops/conv2d_cases.cpp with -fsyntax-only against a full build). Each target
# gets its own header, built with its own flags, so no compiler has to accept one made for
# another target's definitions. COGSTEREO_PCH=OFF builds without them (what a file includes is
# then all it sees).
option(COGSTEREO_PCH "Precompile the common standard headers per target (faster builds)" ON)

# GCC 12 stops treating the precompiled standard headers as system headers for the code it
# inlines from them, so its false positives inside std::string (GCC bug 105329, the reason for
# -Wno-restrict) also show as -Warray-bounds and -Wstringop-overflow. Those two are off with the
# precompiled headers on GCC; a COGSTEREO_PCH=OFF build keeps them.
if(COGSTEREO_PCH AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  list(APPEND COGSTEREO_WARNINGS -Wno-array-bounds -Wno-stringop-overflow)
endif()

set(COGSTEREO_PCH_HEADERS <algorithm> <cmath> <cstdint> <cstdio> <cstring> <filesystem> <fstream> <functional>
                          <map> <memory> <optional> <string> <vector>)

# cogstereo_precompile(target [header ...]): the common headers and these for `target`.
function(cogstereo_precompile target)
  if(COGSTEREO_PCH)
    target_precompile_headers(${target} PRIVATE ${COGSTEREO_PCH_HEADERS} ${ARGN})
  endif()
endfunction()
