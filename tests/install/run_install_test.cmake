# Install test (CTest label `install`), run as `cmake -D... -P run_install_test.cmake`:
#   1. cmake --install <build> --prefix <WORK_DIR>/prefix
#   2. configure tests/install/consumer with CMAKE_PREFIX_PATH=<WORK_DIR>/prefix
#   3. build it
#   4. run its executables (they check config.hpp, a kernel value and the library version)
#   5. the same against the build tree (unisph_DIR=<build>: the build-tree export)
# Any failing step fails the test (FATAL_ERROR -> non-zero exit).
cmake_minimum_required(VERSION 3.25)

foreach(var UNISPH_BUILD_DIR WORK_DIR CONSUMER_SOURCE_DIR GENERATOR EXPECTED_VERSION)
  if(NOT DEFINED ${var} OR "${${var}}" STREQUAL "")
    message(FATAL_ERROR "run_install_test.cmake: -D${var}=... is required")
  endif()
endforeach()
if(NOT CONFIG)
  set(CONFIG Release)
endif()

set(prefix "${WORK_DIR}/prefix")
set(consumer_build "${WORK_DIR}/consumer-build")
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")

function(run_step what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc COMMAND_ECHO STDOUT)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "install test: ${what} failed (${rc})")
  endif()
endfunction()

# 1. Stage the install.
run_step("cmake --install"
  "${CMAKE_COMMAND}" --install "${UNISPH_BUILD_DIR}" --prefix "${prefix}" --config "${CONFIG}")
foreach(f include/unisph/config.hpp include/unisph/kernel/cubic_spline.hpp)
  if(NOT EXISTS "${prefix}/${f}")
    message(FATAL_ERROR "install test: ${f} is missing from the staged install")
  endif()
endforeach()
file(GLOB_RECURSE config_files "${prefix}/*/unisphConfig.cmake")
if(NOT config_files)
  message(FATAL_ERROR "install test: no unisphConfig.cmake under ${prefix}")
endif()

# 2.-4. Configure the consumer with the same generator, compiler and flags (build_args: the
# same for every consumer), build and run it.
set(build_args "")
if(GENERATOR_PLATFORM)
  list(APPEND build_args -A "${GENERATOR_PLATFORM}")
endif()
if(GENERATOR_TOOLSET)
  list(APPEND build_args -T "${GENERATOR_TOOLSET}")
endif()
foreach(var MAKE_PROGRAM CXX_COMPILER CXX_FLAGS EXE_LINKER_FLAGS)  # -D<var> here: CMAKE_<var> there
  if(${var})
    list(APPEND build_args "-DCMAKE_${var}=${${var}}")
  endif()
endforeach()

function(check_consumer label consumer_build)  # ARGN: how to find unisph
  set(configure_args
    -S "${CONSUMER_SOURCE_DIR}" -B "${consumer_build}" -G "${GENERATOR}"
    "-DCMAKE_BUILD_TYPE=${CONFIG}"
    "-DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF"
    ${ARGN} ${build_args})
  run_step("configuring the consumer (${label})" "${CMAKE_COMMAND}" ${configure_args})
  run_step("building the consumer (${label})" "${CMAKE_COMMAND}" --build "${consumer_build}" --config "${CONFIG}")
  foreach(exe consumer consumer_io)
    set(path "")
    foreach(candidate "${consumer_build}/${exe}" "${consumer_build}/${CONFIG}/${exe}"
                      "${consumer_build}/${exe}.exe" "${consumer_build}/${CONFIG}/${exe}.exe")
      if(EXISTS "${candidate}")
        set(path "${candidate}")
        break()
      endif()
    endforeach()
    if(NOT path)
      message(FATAL_ERROR "install test: the consumer build (${label}) produced no ${exe} executable")
    endif()
    run_step("running ${exe} (${label})" "${path}" "${EXPECTED_VERSION}")
  endforeach()
endfunction()

check_consumer("install" "${consumer_build}"
  "-DCMAKE_PREFIX_PATH=${prefix}" "-DUNISPH_EXPECTED_PREFIX=${prefix}")
message(STATUS "install test: find_package(unisph) from ${prefix} works")

# 5. The build tree's export, without installing.
if(NOT EXISTS "${UNISPH_BUILD_DIR}/unisphConfig.cmake" OR NOT EXISTS "${UNISPH_BUILD_DIR}/unisphTargets.cmake")
  message(FATAL_ERROR "install test: ${UNISPH_BUILD_DIR} has no build-tree unisphConfig.cmake / unisphTargets.cmake")
endif()
check_consumer("build tree" "${WORK_DIR}/consumer-build-tree"
  "-Dunisph_DIR=${UNISPH_BUILD_DIR}" "-DUNISPH_EXPECTED_PREFIX=${UNISPH_BUILD_DIR}")
message(STATUS "install test: find_package(unisph) from the build tree ${UNISPH_BUILD_DIR} works")
