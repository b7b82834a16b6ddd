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

add_executable(consumer main.cpp)
target_link_libraries(consumer unisph::unisph)

# unisph::io's exported link interface names hdf5::hdf5 and ZLIB::ZLIB; linking it proves that
# unisphConfig.cmake provides them.
add_executable(consumer_io main_io.cpp)
target_link_libraries(consumer_io unisph::io)
