# Solver tests (issue: the incompressible solver): physics checks of IISPH, DFSPH and
# IISPH-RIC on small 2D scenes (test_solver), the PPE solve's controls (test_pressure_solve),
# and its run control: stop requests, the blow-up bound, the state of a restart
# (test_run_control). Every TEST_CASE is its own CTest test,
# solver.<case>, registered from the executable's --list (unisph_add_test), so that `ctest -j2`
# spreads them over both cores.
unisph_add_test(NAME solver TARGET test_solver SOURCES "${CMAKE_CURRENT_SOURCE_DIR}/test_solver.cpp"
                LABELS solver TIMEOUT 300 ENVIRONMENT OMP_NUM_THREADS=1)
unisph_add_test(NAME solver TARGET test_pressure_solve SOURCES "${CMAKE_CURRENT_SOURCE_DIR}/test_pressure_solve.cpp"
                LABELS solver TIMEOUT 300 ENVIRONMENT OMP_NUM_THREADS=1)
unisph_add_test(NAME solver TARGET test_run_control SOURCES "${CMAKE_CURRENT_SOURCE_DIR}/test_run_control.cpp"
                LABELS solver TIMEOUT 300 ENVIRONMENT OMP_NUM_THREADS=1)
