cmake_minimum_required(VERSION 3.25)
project(unisph VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Incompressible SPH (IISPH, DFSPH, relaxed IISPH) library and CLI")

# FindHDF5's C component compiles a C probe, so the C language must be enabled; no unisph
# source is C.
enable_language(C)

list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
include(UnisphCompilerOptions)

option(UNISPH_OPENMP "Parallelise loops with OpenMP (util/parallel.hpp)" ON)
option(UNISPH_BUILD_TESTS "Build the tests and register them with CTest" ON)
option(UNISPH_BUILD_BENCH "Build the benchmarks in bench/ (not tests)" ON)
option(UNISPH_NATIVE "Compile the unisph targets with -march=native" OFF)

get_property(UNISPH_MULTI_CONFIG GLOBAL PROPERTY GENERATOR_IS_MULTI_CONFIG)
if(NOT UNISPH_MULTI_CONFIG AND NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
  message(STATUS "unisph: no CMAKE_BUILD_TYPE given, using Release")
endif()
if(UNISPH_MULTI_CONFIG)
  set(UNISPH_BUILD_TYPE "multi-config")
else()
  set(UNISPH_BUILD_TYPE "${CMAKE_BUILD_TYPE}")
endif()

# ---------------------------------------------------------------------------------------
# Dependencies
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
if(UNISPH_OPENMP)
  find_package(OpenMP REQUIRED COMPONENTS CXX)
  set(UNISPH_HAVE_OPENMP 1)
else()
  set(UNISPH_HAVE_OPENMP 0)
endif()
if(UNISPH_NATIVE)
  set(UNISPH_NATIVE_VALUE 1)
else()
  set(UNISPH_NATIVE_VALUE 0)
endif()
# Debian's libhdf5-dev has no CMake package; FindHDF5 reads the h5cc wrapper and defines
# the imported target hdf5::hdf5 (the serial C library, /usr/include/hdf5/serial).
find_package(HDF5 REQUIRED COMPONENTS C)
if(NOT TARGET hdf5::hdf5)
  message(FATAL_ERROR "FindHDF5 found HDF5 ${HDF5_VERSION} but defined no hdf5::hdf5 target")
endif()
find_package(ZLIB REQUIRED)
find_package(toml11 3.7 REQUIRED CONFIG)  # Debian's libtoml11-dev: header-only, toml11::toml11
find_package(nlohmann_json 3 REQUIRED CONFIG)  # Debian's nlohmann-json3-dev: header-only, CLI only
message(STATUS "unisph: Eigen ${Eigen3_VERSION}, HDF5 ${HDF5_VERSION}, zlib ${ZLIB_VERSION_STRING}, "
               "toml11 ${toml11_VERSION}, nlohmann_json ${nlohmann_json_VERSION}, OpenMP ${UNISPH_HAVE_OPENMP}")

# ---------------------------------------------------------------------------------------
# Generated files: config.hpp (installed) and version.cpp (keeps libunisph non-empty)
set(UNISPH_GENERATED_INCLUDE_DIR "${PROJECT_BINARY_DIR}/include")
configure_file(cmake/config.hpp.in "${UNISPH_GENERATED_INCLUDE_DIR}/unisph/config.hpp" @ONLY)
configure_file(cmake/version.cpp.in "${PROJECT_BINARY_DIR}/generated/version.cpp" @ONLY)

# ---------------------------------------------------------------------------------------
# unisph::unisph — templated core (headers) + explicit instantiations in src/core
file(GLOB UNISPH_CORE_SOURCES CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/src/core/*.cpp")
add_library(unisph STATIC ${UNISPH_CORE_SOURCES} "${PROJECT_BINARY_DIR}/generated/version.cpp")
add_library(unisph::unisph ALIAS unisph)
target_include_directories(unisph PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${UNISPH_GENERATED_INCLUDE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(unisph PUBLIC Eigen3::Eigen)
if(UNISPH_OPENMP)
  # Public: the headers carry the #pragma omp, so consumers compile and link with OpenMP.
  target_link_libraries(unisph PUBLIC OpenMP::OpenMP_CXX)
endif()
if(UNISPH_NATIVE)
  # Public on purpose: Eigen's fixed-size vector alignment depends on the ISA flags, so every
  # translation unit that shares unisph types must be compiled with the same -march.
  target_compile_options(unisph PUBLIC -march=native)
endif()
# sqrt without errno: the kernel batch loops (kernel/*.hpp evaluate) vectorise only then; unisph
# never reads errno from a math function. Public, since the kernels are templates in headers.
target_compile_options(unisph PUBLIC $<$<CXX_COMPILER_ID:GNU,Clang>:-fno-math-errno>)
unisph_target_defaults(unisph)
set_target_properties(unisph PROPERTIES EXPORT_NAME unisph POSITION_INDEPENDENT_CODE ON)

# ---------------------------------------------------------------------------------------
# unisph::io — case parsing and writers; HDF5, zlib and toml11 stay private
file(GLOB UNISPH_IO_SOURCES CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/src/io/*.cpp")
if(NOT UNISPH_IO_SOURCES)
  configure_file(cmake/empty_io.cpp.in "${PROJECT_BINARY_DIR}/generated/empty_io.cpp" COPYONLY)
  set(UNISPH_IO_SOURCES "${PROJECT_BINARY_DIR}/generated/empty_io.cpp")
endif()
add_library(unisph_io STATIC ${UNISPH_IO_SOURCES})
add_library(unisph::io ALIAS unisph_io)
target_link_libraries(unisph_io
  PUBLIC unisph::unisph
  PRIVATE hdf5::hdf5 ZLIB::ZLIB
          # toml11 is header-only: needed to compile src/io, never to link, so it is kept
          # out of the exported interface (consumers need not have it installed).
          $<BUILD_INTERFACE:toml11::toml11>)
unisph_target_defaults(unisph_io)
set_target_properties(unisph_io PROPERTIES EXPORT_NAME io POSITION_INDEPENDENT_CODE ON)

# ---------------------------------------------------------------------------------------
# Library examples (apps/examples/<name>.cpp -> <build>/bin/example_<name>): programs that use
# the library directly, without a case file.
file(GLOB UNISPH_EXAMPLE_SOURCES CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/apps/examples/*.cpp")
foreach(source IN LISTS UNISPH_EXAMPLE_SOURCES)
  get_filename_component(stem "${source}" NAME_WE)
  add_executable(example_${stem} "${source}")
  target_link_libraries(example_${stem} PRIVATE unisph::unisph)
  unisph_target_defaults(example_${stem})
  set_target_properties(example_${stem} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bin")
endforeach()

# The `unisph` command-line driver (target unisph_cli, file <build>/bin/unisph)
file(GLOB UNISPH_CLI_SOURCES CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/apps/unisph/*.cpp")
if(UNISPH_CLI_SOURCES)
  add_executable(unisph_cli ${UNISPH_CLI_SOURCES})
  target_link_libraries(unisph_cli PRIVATE unisph::io unisph::unisph nlohmann_json::nlohmann_json)
  unisph_target_defaults(unisph_cli)
  set_target_properties(unisph_cli PROPERTIES
    OUTPUT_NAME unisph
    RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bin")
else()
  message(STATUS "unisph: apps/unisph/ has no .cpp file yet; the unisph executable is skipped")
endif()

# ---------------------------------------------------------------------------------------
# Tests and benchmarks
if(UNISPH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(UNISPH_BUILD_BENCH AND EXISTS "${PROJECT_SOURCE_DIR}/bench/CMakeLists.txt")
  add_subdirectory(bench)
endif()

# ---------------------------------------------------------------------------------------
# Install + package config: find_package(unisph 0.1) from an install prefix
set(UNISPH_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/unisph")
install(TARGETS unisph unisph_io
  EXPORT unisphTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY "${PROJECT_SOURCE_DIR}/include/unisph"
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  FILES_MATCHING PATTERN "*.hpp" PATTERN "*.h")
install(FILES "${UNISPH_GENERATED_INCLUDE_DIR}/unisph/config.hpp"
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/unisph)
if(TARGET unisph_cli)
  install(TARGETS unisph_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
install(EXPORT unisphTargets
  NAMESPACE unisph::
  DESTINATION ${UNISPH_INSTALL_CMAKEDIR})

# The library found at build time only seeds the consumer-side search (see the template).
get_target_property(UNISPH_HDF5_C_LIBRARY hdf5::hdf5 IMPORTED_LOCATION)
if(UNISPH_HDF5_C_LIBRARY)
  get_filename_component(UNISPH_HDF5_LIBRARY_HINT "${UNISPH_HDF5_C_LIBRARY}" DIRECTORY)
  get_filename_component(UNISPH_HDF5_LIBRARY_NAME "${UNISPH_HDF5_C_LIBRARY}" NAME_WE)
  string(REGEX REPLACE "^lib" "" UNISPH_HDF5_LIBRARY_NAME "${UNISPH_HDF5_LIBRARY_NAME}")
else()
  set(UNISPH_HDF5_LIBRARY_HINT "")
  set(UNISPH_HDF5_LIBRARY_NAME "")
endif()
set(UNISPH_HDF5_LIBRARY_NAMES ${UNISPH_HDF5_LIBRARY_NAME} hdf5 hdf5_serial)
list(REMOVE_DUPLICATES UNISPH_HDF5_LIBRARY_NAMES)
list(JOIN UNISPH_HDF5_LIBRARY_NAMES " " UNISPH_HDF5_LIBRARY_NAMES)
configure_package_config_file(cmake/unisphConfig.cmake.in
  "${PROJECT_BINARY_DIR}/unisphConfig.cmake"
  INSTALL_DESTINATION ${UNISPH_INSTALL_CMAKEDIR})
write_basic_package_version_file("${PROJECT_BINARY_DIR}/unisphConfigVersion.cmake"
  VERSION ${PROJECT_VERSION}
  COMPATIBILITY SameMajorVersion)
install(FILES "${PROJECT_BINARY_DIR}/unisphConfig.cmake" "${PROJECT_BINARY_DIR}/unisphConfigVersion.cmake"
  DESTINATION ${UNISPH_INSTALL_CMAKEDIR})
