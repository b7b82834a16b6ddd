# Test helpers for tests/* subdirectories.
#
#   unisph_add_test(NAME <ctest-name>
#                   SOURCES <files...> [TARGET <executable>]   # build a test executable, or
#                   COMMAND <command...>                       # run an existing command
#                   LABELS <labels...>                         # unit, validation, stability, install, ...
#                   [TIMEOUT <seconds>]                        # default 120
#                   [ARGS <arguments...>]                      # appended to the command
#                   [WORKING_DIRECTORY <dir>]                  # default: the source root
#                   [LINK_LIBRARIES <targets...>]              # extra libraries for SOURCES
#                   [ENVIRONMENT <VAR=value...>]
#                   [PROPERTIES <ctest properties...>])        # e.g. FIXTURES_REQUIRED run_dam_break
#
# A SOURCES test links unisph_test_support (tests/support/check.hpp harness with its main),
# unisph::unisph, unisph::io and hdf5::hdf5 (to read files back), and is compiled with
# UNISPH_SOURCE_DIR / UNISPH_BINARY_DIR (string literals: the repository and the build tree).
# The executable is named TARGET, by default "test_" + NAME with every non-alphanumeric
# character replaced by "_".
# Inside COMMAND and ARGS, generator expressions work: $<TARGET_FILE:unisph_cli> is the CLI.
# Lists passed as one quoted argument are split (LABELS "unit;slow" is two labels), so set a
# list-valued test property (e.g. two FIXTURES_REQUIRED) with set_tests_properties directly.
#
# Also defined: UNISPH_PYTHON (Debian's /usr/bin/python3 when present) and UNISPH_PVPYTHON
# (ParaView's pvpython, empty when not found), for tests that check output with ParaView.
include_guard(GLOBAL)
include(UnisphCompilerOptions)

if(EXISTS /usr/bin/python3)
  set(UNISPH_PYTHON /usr/bin/python3 CACHE FILEPATH "Python with Debian's numpy/matplotlib/paraview")
else()
  find_program(UNISPH_PYTHON NAMES python3 python)
endif()
find_program(UNISPH_PVPYTHON NAMES pvpython)
if(NOT UNISPH_PVPYTHON)
  set(UNISPH_PVPYTHON "")
endif()

# ThreadSanitizer builds with LLVM's OpenMP runtime: its TSan tool, archer (beside libomp),
# tells TSan about OpenMP's barriers and tasks, so every test loads it (OMP_TOOL_LIBRARIES).
# Without it (GCC's libgomp) work on pooled threads is reported as a race.
set(UNISPH_OMP_TOOL_ENV "")
if(CMAKE_CXX_FLAGS MATCHES "-fsanitize=thread" AND OpenMP_omp_LIBRARY)
  get_filename_component(_unisph_omp_dir "${OpenMP_omp_LIBRARY}" DIRECTORY)
  find_library(UNISPH_ARCHER_LIBRARY NAMES archer HINTS "${_unisph_omp_dir}" NO_DEFAULT_PATH)
  if(UNISPH_ARCHER_LIBRARY)
    set(UNISPH_OMP_TOOL_ENV "OMP_TOOL_LIBRARIES=${UNISPH_ARCHER_LIBRARY}")
    message(STATUS "unisph: ThreadSanitizer with archer (${UNISPH_ARCHER_LIBRARY})")
  else()
    message(WARNING "unisph: ThreadSanitizer with ${OpenMP_omp_LIBRARY} but no archer beside it: OpenMP loops will report false races")
  endif()
endif()

# unisph_configure_test_target(<target>): what every test executable gets.
function(unisph_configure_test_target target)
  # hdf5::hdf5 too: tests read written files back with the HDF5 C API (the library keeps it
  # private, so it would not reach them otherwise).
  target_link_libraries(${target} PRIVATE unisph_test_support unisph::unisph unisph::io hdf5::hdf5)
  target_include_directories(${target} PRIVATE "${PROJECT_SOURCE_DIR}/tests/support")
  target_compile_definitions(${target} PRIVATE
    UNISPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    UNISPH_BINARY_DIR="${PROJECT_BINARY_DIR}")
  unisph_target_defaults(${target})
endfunction()

function(unisph_add_test)
  cmake_parse_arguments(arg ""
    "NAME;TARGET;TIMEOUT;WORKING_DIRECTORY"
    "SOURCES;COMMAND;LABELS;ARGS;LINK_LIBRARIES;ENVIRONMENT;PROPERTIES" ${ARGN})
  if(arg_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "unisph_add_test: unknown arguments: ${arg_UNPARSED_ARGUMENTS}")
  endif()
  if(NOT arg_NAME)
    message(FATAL_ERROR "unisph_add_test: NAME is required")
  endif()
  if(NOT arg_LABELS)
    message(FATAL_ERROR "unisph_add_test(${arg_NAME}): LABELS is required")
  endif()
  if((arg_SOURCES AND arg_COMMAND) OR (NOT arg_SOURCES AND NOT arg_COMMAND))
    message(FATAL_ERROR "unisph_add_test(${arg_NAME}): give exactly one of SOURCES or COMMAND")
  endif()
  if(NOT arg_TIMEOUT)
    set(arg_TIMEOUT 120)
  endif()
  if(NOT arg_WORKING_DIRECTORY)
    set(arg_WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}")
  endif()

  if(arg_SOURCES)
    if(NOT arg_TARGET)
      string(MAKE_C_IDENTIFIER "test_${arg_NAME}" arg_TARGET)
    endif()
    add_executable(${arg_TARGET} ${arg_SOURCES})
    unisph_configure_test_target(${arg_TARGET})
    if(arg_LINK_LIBRARIES)
      target_link_libraries(${arg_TARGET} PRIVATE ${arg_LINK_LIBRARIES})
    endif()
    set(command $<TARGET_FILE:${arg_TARGET}>)
  else()
    if(arg_TARGET)
      message(FATAL_ERROR "unisph_add_test(${arg_NAME}): TARGET only goes with SOURCES")
    endif()
    set(command ${arg_COMMAND})
  endif()

  add_test(NAME ${arg_NAME} COMMAND ${command} ${arg_ARGS}
           WORKING_DIRECTORY "${arg_WORKING_DIRECTORY}")
  set_tests_properties(${arg_NAME} PROPERTIES LABELS "${arg_LABELS}" TIMEOUT ${arg_TIMEOUT})
  if(UNISPH_OMP_TOOL_ENV)
    list(APPEND arg_ENVIRONMENT "${UNISPH_OMP_TOOL_ENV}")
  endif()
  if(arg_ENVIRONMENT)
    set_tests_properties(${arg_NAME} PROPERTIES ENVIRONMENT "${arg_ENVIRONMENT}")
  endif()
  if(arg_PROPERTIES)
    set_tests_properties(${arg_NAME} PROPERTIES ${arg_PROPERTIES})
  endif()
endfunction()
