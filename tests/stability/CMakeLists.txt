# Stability checks (label stability, docs/stability.md): each runs the `unisph` CLI on the small
# scenes cases/stability_*.toml and asserts a known failure mode where it occurs and its absence
# where the method should be robust. The full sweeps are bench/study_stability.py. One OpenMP
# thread per run: ctest runs tests side by side, and two processes spinning two threads each on
# two cores run 10-20x slower. The checks time nothing.
# Without the CLI or Python the suite is not registered; the failing test stability.missing_tools
# says what is missing instead (cmake/UnisphTesting.cmake).
unisph_require_tools(stability have_tools CLI PYTHON)
if(NOT have_tools)
  return()
endif()

set(stability_work "${CMAKE_CURRENT_BINARY_DIR}/work")

# stability_check(<name> <script stem> <timeout s>): tests/stability/check_<stem>.py UNISPH WORK_DIR
function(stability_check name stem timeout)
  unisph_add_test(NAME stability.${name}
                  COMMAND "${UNISPH_PYTHON}" "${CMAKE_CURRENT_SOURCE_DIR}/check_${stem}.py"
                  ARGS $<TARGET_FILE:unisph_cli> "${stability_work}/${name}"
                  LABELS stability TIMEOUT ${timeout}
                  ENVIRONMENT OMP_NUM_THREADS=1 PYTHONDONTWRITEBYTECODE=1)
endfunction()

stability_check(relaxed_constraint relaxed_constraint 300)
stability_check(pressure_noise pressure_noise 300)
stability_check(relaxation relaxation 300)
stability_check(step_and_tolerance step_and_tolerance 300)
stability_check(end_step end_step 300)
stability_check(resting_tank resting_tank 300)
# One test per method (each 11-40 s on one core), so that ctest -j2 runs them side by side.
foreach(method iisph dfsph iisph-ric)
  unisph_add_test(NAME stability.refinement_guard.${method}
                  COMMAND "${UNISPH_PYTHON}" "${CMAKE_CURRENT_SOURCE_DIR}/check_refinement_guard.py"
                  ARGS $<TARGET_FILE:unisph_cli> "${stability_work}/refinement_guard" ${method}
                  LABELS stability TIMEOUT 200
                  ENVIRONMENT OMP_NUM_THREADS=1 PYTHONDONTWRITEBYTECODE=1)
endforeach()
