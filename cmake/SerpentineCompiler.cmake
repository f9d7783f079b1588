# Compiler launcher, warnings and sanitizers for Serpentine's own targets.

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_C_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

# serpentine_target_defaults(<target>): C++17, position-independent code (the Python module links
# the static libraries), warnings (as errors when SERPENTINE_WERROR) for our code only; third-party
# headers come in as SYSTEM includes through their imported targets. A library serpentine_<x> also
# gets its alias serpentine::<x> and joins the installed set (cmake/SerpentineInstall.cmake).
function(serpentine_target_defaults target)
  target_compile_features(${target} PUBLIC cxx_std_17)
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  get_target_property(type ${target} TYPE)
  if(type STREQUAL "STATIC_LIBRARY" AND target MATCHES "^serpentine_(.+)$")
    add_library(serpentine::${CMAKE_MATCH_1} ALIAS ${target})
    set_target_properties(${target} PROPERTIES EXPORT_NAME ${CMAKE_MATCH_1})
    set_property(GLOBAL APPEND PROPERTY SERPENTINE_LIBRARIES ${target})
  endif()
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                                           -Wold-style-cast -Wcast-align -Woverloaded-virtual)
  # Floating-point exceptions are never trapped or tested here, and without that promise GCC calls
  # libm for every std::floor (x86-64's baseline has no rounding instruction): the cell lookups of
  # the welding and the nearest-point search spent more time in those calls than in their tables
  # (docs/architecture.md, "Compiler flags"). Values are unchanged: no reassociation, no contraction.
  target_compile_options(${target} PRIVATE -fno-trapping-math)
  if(SERPENTINE_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

if(SERPENTINE_SANITIZE)
  # -O1 -g1 (line tables: the reports still name file and line), placed after the build type's
  # flags: the sanitized build compiled twice as fast as at -O2 -g, which kept CI within its time
  # (docs/architecture.md, "Continuous integration").
  add_compile_options(-O1 -g1 -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

if(SERPENTINE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SERPENTINE_FUZZ needs clang: CC=clang CXX=clang++ (bash cmake/bootstrap.sh fuzz)")
  endif()
  # Coverage instrumentation and sanitizers in our code; the harnesses link libFuzzer's main.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
