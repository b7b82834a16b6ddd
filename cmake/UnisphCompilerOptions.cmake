# Compiler settings shared by every unisph target (library, CLI, tests, benchmarks).
# Settings go on targets, never through add_definitions / global flags.
include_guard(GLOBAL)

# unisph_target_warnings(<target>): the house warning set, PRIVATE so consumers are unaffected.
function(unisph_target_warnings target)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  elseif(MSVC)
    target_compile_options(${target} PRIVATE /W4 /permissive-)
  endif()
endfunction()

# unisph_target_defaults(<target>): C++20 without extensions plus the warnings.
function(unisph_target_defaults target)
  get_target_property(type ${target} TYPE)
  if(type STREQUAL "EXECUTABLE")
    target_compile_features(${target} PRIVATE cxx_std_20)
  else()
    target_compile_features(${target} PUBLIC cxx_std_20)
  endif()
  set_target_properties(${target} PROPERTIES CXX_EXTENSIONS OFF)
  unisph_target_warnings(${target})
endfunction()
