# Test helpers for tests/* subdirectories.
#
#   unisph_add_test(NAME <ctest-name>
#                   SOURCES <files...> [TARGET <executable>]   # build a test executable, or
#                   COMMAND <command...>                       # run an existing command
#                   LABELS <labels...>                         # unit, validation, stability, install, ...
#                   [TIMEOUT <seconds>]                        # default 120
#                   [ARGS <arguments...>]                      # appended to the command (COMMAND only)
#                   [WORKING_DIRECTORY <dir>]                  # default: the source root
#                   [LINK_LIBRARIES <targets...>]              # extra libraries for SOURCES
#                   [ENVIRONMENT <VAR=value...>]
#                   [PROPERTIES <ctest properties...>])        # e.g. FIXTURES_REQUIRED run_dam_break
#
# A SOURCES test links unisph_test_support (tests/support/check.hpp harness with its main),
# unisph::unisph, unisph::io and hdf5::hdf5 (to read files back), and is compiled with
# UNISPH_SOURCE_DIR / UNISPH_BINARY_DIR (string literals: the repository and the build tree).
# The executable is named TARGET, by default "test_" + NAME with every non-alphanumeric
# character replaced by "_". Each of its TEST_CASEs becomes its own CTest test, NAME.<case>,
# registered from the binary's own `--list` after every link (unisph_discover_cases): no case
# name is copied by hand, and `ctest -j` spreads the cases over the cores. Every case has
# SKIP_RETURN_CODE 77 (SKIP() in check.hpp): a case that cannot check what it is for on this
# machine shows as "Skipped", not "Passed".
# Inside COMMAND and ARGS, generator expressions work: $<TARGET_FILE:unisph_cli> is the CLI.
# Lists passed as one quoted argument are split (LABELS "unit;slow" is two labels), so set a
# list-valued test property (e.g. two FIXTURES_REQUIRED) with set_tests_properties directly
# (COMMAND tests only).
#
#   unisph_require_tools(<suite> <out-var> [CLI] [PYTHON])
# sets <out-var> to TRUE when the suite's tools are there. Otherwise it sets it to FALSE,
# warns at configure time and registers the test <suite>.missing_tools, which fails and says
# what is missing: a suite never vanishes silently from a CTest run.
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

# unisph_quote_properties(<out-var> <property> <value> ...): "KEY [==[value]==] ..." for a
# CTest script (each value one argument; a list stays one ;-separated argument).
function(unisph_quote_properties out)
  set(text "")
  set(args ${ARGN})
  list(LENGTH args n)
  math(EXPR odd "${n} % 2")
  if(odd)
    message(FATAL_ERROR "unisph_quote_properties: properties come in KEY VALUE pairs: ${ARGN}")
  endif()
  set(k 0)
  while(k LESS n)
    list(GET args ${k} key)
    math(EXPR v "${k} + 1")
    list(GET args ${v} value)
    # A list value travels through the argument lists with its ';' as <UNISPH_SEMI>.
    string(REPLACE "<UNISPH_SEMI>" ";" value "${value}")
    string(APPEND text " ${key} [==[${value}]==]")
    math(EXPR k "${k} + 2")
  endwhile()
  set(${out} "${text}" PARENT_SCOPE)
endfunction()

# unisph_discover_cases(<target> <prefix> <property> <value> ...): one CTest test
# <prefix>.<case> per TEST_CASE of <target>, with the given properties. After every link,
# tests/support/discover_cases.cmake writes the names from `<target> --list`; a CTest include
# file (TEST_INCLUDE_FILES) registers them. Before the first build CTest shows the failing
# test <prefix>.NOT_BUILT.
function(unisph_discover_cases target prefix)
  unisph_quote_properties(properties SKIP_RETURN_CODE 77 ${ARGN})
  set(names_file "${CMAKE_CURRENT_BINARY_DIR}/${target}_cases.cmake")
  set(include_file "${CMAKE_CURRENT_BINARY_DIR}/${target}_tests.cmake")
  add_custom_command(TARGET ${target} POST_BUILD
    COMMAND "${CMAKE_COMMAND}" "-DEXECUTABLE=$<TARGET_FILE:${target}>" "-DOUT=${names_file}"
            -P "${PROJECT_SOURCE_DIR}/tests/support/discover_cases.cmake"
    COMMENT "Listing the test cases of ${target}"
    VERBATIM)
  # A new discover_cases.cmake relinks the test, so that its list is written again.
  set_property(TARGET ${target} APPEND PROPERTY LINK_DEPENDS "${PROJECT_SOURCE_DIR}/tests/support/discover_cases.cmake")
  # (Every include file runs in the same CTest scope: unisph_case_count is reset first.)
  file(GENERATE OUTPUT "${include_file}" CONTENT
"# Generated by unisph_discover_cases (cmake/UnisphTesting.cmake): the cases of ${target}.
unset(unisph_case_count)
if(EXISTS [==[${names_file}]==])
  include([==[${names_file}]==])
endif()
if(DEFINED unisph_case_count)
  math(EXPR unisph_last \"\${unisph_case_count} - 1\")
  foreach(unisph_k RANGE \${unisph_last})
    set(unisph_case \"\${unisph_case_\${unisph_k}}\")
    add_test(\"${prefix}.\${unisph_case}\" [==[$<TARGET_FILE:${target}>]==] \"\${unisph_case}\")
    set_tests_properties(\"${prefix}.\${unisph_case}\" PROPERTIES${properties})
  endforeach()
else()
  add_test([==[${prefix}.NOT_BUILT]==] [==[${prefix}.NOT_BUILT]==])
  set_tests_properties([==[${prefix}.NOT_BUILT]==] PROPERTIES${properties})
endif()
")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${include_file}")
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
  if(UNISPH_OMP_TOOL_ENV)
    list(APPEND arg_ENVIRONMENT "${UNISPH_OMP_TOOL_ENV}")
  endif()

  if(arg_SOURCES)
    if(arg_ARGS)
      message(FATAL_ERROR "unisph_add_test(${arg_NAME}): ARGS only goes with COMMAND (a SOURCES test runs one case per CTest test)")
    endif()
    if(NOT arg_TARGET)
      string(MAKE_C_IDENTIFIER "test_${arg_NAME}" arg_TARGET)
    endif()
    add_executable(${arg_TARGET} ${arg_SOURCES})
    unisph_configure_test_target(${arg_TARGET})
    if(arg_LINK_LIBRARIES)
      target_link_libraries(${arg_TARGET} PRIVATE ${arg_LINK_LIBRARIES})
    endif()
    # Lists (several labels, several environment entries) stay one value: unisph_quote_properties
    # turns <UNISPH_SEMI> back into ';'.
    string(REPLACE ";" "<UNISPH_SEMI>" labels "${arg_LABELS}")
    set(properties LABELS "${labels}" TIMEOUT ${arg_TIMEOUT} WORKING_DIRECTORY "${arg_WORKING_DIRECTORY}")
    if(arg_ENVIRONMENT)
      string(REPLACE ";" "<UNISPH_SEMI>" env "${arg_ENVIRONMENT}")
      list(APPEND properties ENVIRONMENT "${env}")
    endif()
    unisph_discover_cases(${arg_TARGET} ${arg_NAME} ${properties} ${arg_PROPERTIES})
    return()
  endif()
  if(arg_TARGET)
    message(FATAL_ERROR "unisph_add_test(${arg_NAME}): TARGET only goes with SOURCES")
  endif()

  add_test(NAME ${arg_NAME} COMMAND ${arg_COMMAND} ${arg_ARGS}
           WORKING_DIRECTORY "${arg_WORKING_DIRECTORY}")
  set_tests_properties(${arg_NAME} PROPERTIES LABELS "${arg_LABELS}" TIMEOUT ${arg_TIMEOUT})
  if(arg_ENVIRONMENT)
    set_tests_properties(${arg_NAME} PROPERTIES ENVIRONMENT "${arg_ENVIRONMENT}")
  endif()
  if(arg_PROPERTIES)
    set_tests_properties(${arg_NAME} PROPERTIES ${arg_PROPERTIES})
  endif()
endfunction()

# unisph_require_tools(<suite> <out-var> [CLI] [PYTHON]): see the top of this file.
function(unisph_require_tools suite out)
  set(missing "")
  foreach(tool IN LISTS ARGN)
    if(tool STREQUAL "CLI" AND NOT TARGET unisph_cli)
      list(APPEND missing "the unisph CLI (target unisph_cli: apps/unisph/*.cpp)")
    elseif(tool STREQUAL "PYTHON" AND NOT UNISPH_PYTHON)
      list(APPEND missing "Python 3 with numpy (UNISPH_PYTHON, which scripts/install-deps.sh --with-tests provides)")
    elseif(NOT tool MATCHES "^(CLI|PYTHON)$")
      message(FATAL_ERROR "unisph_require_tools(${suite}): unknown tool ${tool}")
    endif()
  endforeach()
  if(NOT missing)
    set(${out} TRUE PARENT_SCOPE)
    return()
  endif()
  string(REPLACE ";" ", " missing "${missing}")
  set(what "the ${suite} tests need ${missing}")
  message(WARNING "unisph: ${what}; the test ${suite}.missing_tools fails in their place")
  add_test(NAME ${suite}.missing_tools COMMAND "${CMAKE_COMMAND}" "-DWHAT=${what}"
           -P "${PROJECT_SOURCE_DIR}/tests/support/missing_tools.cmake")
  set_tests_properties(${suite}.missing_tools PROPERTIES LABELS ${suite} TIMEOUT 10)
  set(${out} FALSE PARENT_SCOPE)
endfunction()
