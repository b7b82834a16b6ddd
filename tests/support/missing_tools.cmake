# The test <suite>.missing_tools (unisph_require_tools in cmake/UnisphTesting.cmake): fails,
# saying what the suite needs. cmake -DWHAT=<text> -P missing_tools.cmake
message(FATAL_ERROR "FAIL: ${WHAT}. Install it (scripts/install-deps.sh --with-tests) and re-run cmake.")
