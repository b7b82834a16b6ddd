# Solver tests (issue: the incompressible solver): physics checks of IISPH, DFSPH and
# IISPH-RIC on small 2D scenes. One executable; every TEST_CASE is its own CTest test so that
# `ctest -j2` spreads them over both cores.
set(UNISPH_SOLVER_CASES
  hydrostatic_iisph hydrostatic_dfsph hydrostatic_iisph_ric
  blended_alpha_one_is_iisph blended_alpha_zero_shrinks dfsph_divergence_within_tolerance
  kmax_warnings_counted dam_break_all_formulations two_solvers_one_process threads_identical
  float_and_3d_run outside_depth_reported lone_particle_wall_rebound
  warm_start_carries_pressure)
foreach(case IN LISTS UNISPH_SOLVER_CASES)
  if(NOT TARGET test_solver)
    unisph_add_test(NAME solver.${case} TARGET test_solver SOURCES "${CMAKE_CURRENT_SOURCE_DIR}/test_solver.cpp"
                    LABELS solver TIMEOUT 300 ARGS ${case}
                    ENVIRONMENT OMP_NUM_THREADS=1)
  else()
    unisph_add_test(NAME solver.${case} COMMAND $<TARGET_FILE:test_solver> LABELS solver TIMEOUT 300 ARGS ${case}
                    ENVIRONMENT OMP_NUM_THREADS=1)
  endif()
endforeach()
