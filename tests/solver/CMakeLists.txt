# Solver tests (issue: the incompressible solver): physics checks of IISPH, DFSPH and
# IISPH-RIC on small 2D scenes. One executable; every TEST_CASE is its own CTest test,
# solver.<case>, registered from `test_solver --list` (unisph_add_test), so that `ctest -j2`
# spreads them over both cores.
unisph_add_test(NAME solver TARGET test_solver SOURCES "${CMAKE_CURRENT_SOURCE_DIR}/test_solver.cpp"
                LABELS solver TIMEOUT 300 ENVIRONMENT OMP_NUM_THREADS=1)
