# A downstream project, built by the install test against a staged `cmake --install`.
cmake_minimum_required(VERSION 3.25)
project(unisph_consumer LANGUAGES CXX)

find_package(unisph 0.1 REQUIRED)

# The package must come from the staged prefix, not from some other unisph on the machine.
if(UNISPH_EXPECTED_PREFIX)
  file(REAL_PATH "${unisph_DIR}" found_dir)
  file(REAL_PATH "${UNISPH_EXPECTED_PREFIX}" expected_prefix)
  string(FIND "${found_dir}/" "${expected_prefix}/" at)
  if(NOT at EQUAL 0)
    message(FATAL_ERROR "unisph was found in ${unisph_DIR}, outside ${UNISPH_EXPECTED_PREFIX}")
  endif()
endif()
message(STATUS "consumer: unisph ${unisph_VERSION} from ${unisph_DIR}")

# The exported targets must not impose unisph's build flags (its SIMD level, -fno-math-errno)
# on this project: those stay inside the library; -fno-math-errno is the opt-in target's.
foreach(tgt unisph::unisph unisph::io)
  get_target_property(opts ${tgt} INTERFACE_COMPILE_OPTIONS)
  if(opts AND opts MATCHES "(^|;|:)(-march=|-mavx|-mfma|/arch:|-fno-math-errno)")
    message(FATAL_ERROR "${tgt} exports build flags to consumers: ${opts}")
  endif()
endforeach()
if(NOT TARGET unisph::no_math_errno)
  message(FATAL_ERROR "unisph::no_math_errno is missing from the package")
endif()
get_target_property(opts unisph::no_math_errno INTERFACE_COMPILE_OPTIONS)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang" AND NOT opts MATCHES "-fno-math-errno")
  message(FATAL_ERROR "unisph::no_math_errno carries ${opts}, not -fno-math-errno")
endif()

# Built with this project's flags (generic x86-64 unless CMAKE_CXX_FLAGS says otherwise) against
# a library that may be built for AVX2 or AVX-512: unisph's shared types are DontAlign, so their
# layout is the same in both.
add_executable(consumer main.cpp)
target_link_libraries(consumer unisph::unisph)

# unisph::io's exported link interface names hdf5::hdf5 and ZLIB::ZLIB; linking it proves that
# unisphConfig.cmake provides them.
add_executable(consumer_io main_io.cpp)
target_link_libraries(consumer_io unisph::io)
