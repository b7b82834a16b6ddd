# Compiler settings shared by every unisph target (library, CLI, examples, tests, benchmarks).
# Settings go on targets, never through add_definitions / global flags, and all of them are
# PRIVATE: nothing here reaches a consumer of the install (or a parent project).
include_guard(GLOBAL)

# unisph_target_warnings(<target>): the house warning set, PRIVATE so consumers are unaffected.
function(unisph_target_warnings target)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  elseif(MSVC)
    target_compile_options(${target} PRIVATE /W4 /permissive-)
  endif()
endfunction()

# unisph_simd_flags(<choice> <out-var>): the compiler flags of one UNISPH_SIMD level
# (NONE: none, i.e. the compiler's default target, generic x86-64 for Debian's GCC).
# Every level with FMA also gets -ffp-contract=off: the code relies on each expression being
# rounded as written (one rounding of |x_i - x_j|^2 for every support test, Blended{1} giving
# IISPH's bits), and GCC's default contraction into FMA breaks both (measured with AVX2:
# unit.neighbor_search's lattice on cell faces, solver.blended_alpha_one_is_iisph and
# stability.relaxed_constraint failed). FMA is still used where the code asks for it.
# AVX512 also gets -mprefer-vector-width=256: the compiler's vectorised loops use 8 lanes (the
# hand-written AVX-512 kernels, e.g. neighbor/select_avx512.hpp, keep their 16). The row sums of
# the PPE operator run ~30 pairs per row, which 16 lanes split into one vector step and a scalar
# remainder of up to 15 pairs (perf: the remainder loop was the hottest code of the residual
# pass); 8 lanes leave at most 7. A hand-written 8-lane kernel with masked remainders (hardware
# or scalar gathers) was slower than the compiler's 8-lane loops and was not kept. Measured on an AMD EPYC (Zen 4, AVX-512)
# 2-core VM, peer 3D dam break (59k, DFSPH, float, 1 thread, to 0.3 s, ABAB): solver time 21.9 /
# 20.4 s with 512-bit loops against 18.2 / 17.8 s (-15 %), the solves -18 % (docs/performance.md).
function(unisph_simd_flags choice out)
  set(flags "")
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    if(choice STREQUAL "AVX2")
      set(flags -mavx2 -mfma -ffp-contract=off)
    elseif(choice STREQUAL "AVX512")
      set(flags -mavx512f -mavx512cd -mavx512vl -mavx512dq -mavx512bw -mavx2 -mfma -ffp-contract=off
                -mprefer-vector-width=256)
    elseif(choice STREQUAL "NATIVE")
      set(flags -march=native -ffp-contract=off)
    endif()
  elseif(MSVC)
    if(choice STREQUAL "AVX2")
      set(flags /arch:AVX2)
    elseif(choice STREQUAL "AVX512" OR choice STREQUAL "NATIVE")
      set(flags /arch:AVX512)
    endif()
  endif()
  set(${out} "${flags}" PARENT_SCOPE)
endfunction()

# unisph_detect_simd(<out-var>): the widest of AVX512, AVX2 (with FMA) that both the compiler
# targets and this machine runs (a probe compiled with the level's flags that asks the CPU,
# __builtin_cpu_supports, which also checks that the OS saves the registers), else NONE.
# Cross builds and compilers without the builtin get NONE.
function(unisph_detect_simd out)
  set(result NONE)
  if(NOT CMAKE_CROSSCOMPILING AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang"
     AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64")
    include(CheckCXXSourceRuns)
    foreach(level AVX512 AVX2)
      if(level STREQUAL "AVX512")
        set(body "__m512d v = _mm512_set1_pd(x); v = _mm512_fmadd_pd(v, v, v); return _mm512_reduce_add_pd(v) > 0 ? 0 : 1;")
      else()
        set(body "__m256d v = _mm256_set1_pd(x); v = _mm256_fmadd_pd(v, v, v); double r[4]; _mm256_storeu_pd(r, v); return r[0] > 0 ? 0 : 1;")
      endif()
      unisph_simd_flags(${level} flags)
      # The CPU features asked for are the level's -m<feature> flags (-mavx2 -> "avx2"); a tuning
      # flag with a value (-mprefer-vector-width=256) names no feature and is not asked for (asking
      # is a compile error, which made AUTO fall back to AVX2 on every AVX-512 machine).
      set(checks "")
      foreach(flag IN LISTS flags)
        if(flag MATCHES "^-m([a-z0-9_.-]+)$")
          string(APPEND checks "  if (!__builtin_cpu_supports(\"${CMAKE_MATCH_1}\")) return 1;\n")
        endif()
      endforeach()
      list(JOIN flags " " CMAKE_REQUIRED_FLAGS)
      set(CMAKE_REQUIRED_QUIET ON)
      # Two steps: ask the CPU first, then run the level's instructions (volatile input: not folded).
      check_cxx_source_runs("#include <immintrin.h>
int probe(double x) { ${body} }
int main() {
  __builtin_cpu_init();
${checks}  volatile double x = 1.5;
  return probe(x);
}" UNISPH_SIMD_HOST_HAS_${level})
      if(UNISPH_SIMD_HOST_HAS_${level})
        set(result ${level})
        break()
      endif()
    endforeach()
  endif()
  set(${out} ${result} PARENT_SCOPE)
endfunction()

# unisph_target_defaults(<target>): C++20 without extensions, the warnings, errno-free math and
# the SIMD flags of UNISPH_SIMD (UNISPH_SIMD_FLAGS, set by the top CMakeLists.txt).
function(unisph_target_defaults target)
  get_target_property(type ${target} TYPE)
  if(type STREQUAL "EXECUTABLE")
    target_compile_features(${target} PRIVATE cxx_std_20)
  else()
    target_compile_features(${target} PUBLIC cxx_std_20)
  endif()
  set_target_properties(${target} PROPERTIES CXX_EXTENSIONS OFF)
  # sqrt without errno, and floating-point selects if-converted (-fno-trapping-math): the kernel
  # batch loops (kernel/*.hpp evaluate) vectorise only with both (GCC 12 otherwise reports
  # "control flow in loop" and runs them scalar: the pair builder took 25 % longer, measured in
  # docs/performance.md 0i). unisph never reads errno from a math function nor a floating-point
  # exception flag, and neither flag changes a value (the same steps.csv bits with and without
  # -fno-trapping-math). Private: -fno-math-errno changes the meaning of every math call in a
  # translation unit, so a consumer opts in (unisph::no_math_errno), it is not imposed.
  unisph_target_warnings(${target})
  target_compile_options(${target} PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-fno-math-errno -fno-trapping-math>)
  if(UNISPH_SIMD_FLAGS)
    target_compile_options(${target} PRIVATE ${UNISPH_SIMD_FLAGS})
  endif()
endfunction()
