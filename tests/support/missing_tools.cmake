# The test <suite>.missing_tools (unisph_require_tools in cmake/UnisphTesting.cmake): fails,
# saying what the suite needs. cmake -DWHAT=<text> -P missing_tools.cmake
message(FATAL_ERROR "FAIL: ${WHAT}. Re-run cmake once it is there: the suite's tests are not registered.")
