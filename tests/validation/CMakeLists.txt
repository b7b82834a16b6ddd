# Validation suite (label validation; docs/validation.md). One CTest test per (case, method):
# a Python check (check_<case>.py) runs `unisph run` on a case of cases/, reads the run's
# files and compares them with the analytic solution or the experiment (data/). Each run uses
# one OpenMP thread: ctest -j2 runs two at once on two cores.
# The full resolutions are run by scripts/validate-full.sh, which writes docs/validation.md.
# Without the CLI or Python the suite is not registered; the failing test validation.missing_tools
# says what is missing instead (cmake/UnisphTesting.cmake).
unisph_require_tools(validation have_tools CLI PYTHON)
if(NOT have_tools)
  return()
endif()

set(val_dir "${CMAKE_CURRENT_SOURCE_DIR}")
set(val_cases "${PROJECT_SOURCE_DIR}/cases")
set(val_work "${CMAKE_CURRENT_BINARY_DIR}/work")
set(val_methods iisph dfsph iisph-ric)

# validation_case(<name> <check script stem> <case file> <timeout s> [extra check arguments...])
# adds validation.<name>.<method> for every method in val_methods.
function(validation_case name check case timeout)
  foreach(method IN LISTS val_methods)
    set(test validation.${name}.${method})
    unisph_add_test(NAME ${test}
      COMMAND ${UNISPH_PYTHON} "${val_dir}/check_${check}.py"
      ARGS --unisph $<TARGET_FILE:unisph_cli> --case "${val_cases}/${case}" --method ${method}
           --out "${val_work}/${name}.${method}" --json "${val_work}/${name}.${method}/result.json" ${ARGN}
      LABELS validation
      TIMEOUT ${timeout}
      WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}"
      ENVIRONMENT OMP_NUM_THREADS=1)
  endforeach()
endfunction()

# CI wall times (one thread, Debian 12, 2 shared cores) are in docs/validation.md.
validation_case(hydrostatic_2d     hydrostatic   hydrostatic_2d_ci.toml        120)
validation_case(hydrostatic_3d     hydrostatic   hydrostatic_3d_ci.toml        150)
# The dam-break gate is set at the full resolution (validation.md); dam_break_2d.toml runs in
# seconds, so CI checks it there.
validation_case(dam_break_2d       dam_break     dam_break_2d.toml             150)
# Its first 0.02 s against the analytic small-time solution (start pressure, face acceleration).
validation_case(dam_break_onset_2d dam_break_onset dam_break_onset_2d_ci.toml  60)
validation_case(taylor_green_2d    taylor_green  taylor_green_2d_ci.toml        90)
# The same vortex at Re = 1 (U = 0.01): the pressure is negligible, so this isolates the
# viscosity operator and the periodic neighbour search; the specification gates are asserted.
validation_case(taylor_green_stokes taylor_green taylor_green_2d_ci.toml        90
                --set block[0].taylor_green.amplitude=0.01 --strict)
validation_case(poiseuille_2d      poiseuille    poiseuille_2d_ci.toml          90)
validation_case(lid_driven_cavity_2d cavity      lid_driven_cavity_2d_ci.toml  240)
validation_case(elliptic_drop_2d   elliptic_drop elliptic_drop_2d_ci.toml       60)
# Lobovsky et al. 2014 (wall pressure on the downstream wall, docs/validation.md): the gates
# of issue 13 are asserted on the CI variant too (no measured-level bound).
validation_case(lobovsky_2d        lobovsky      lobovsky_2d_ci.toml           120)
# The same experiment in its 150 mm wide tank (3D): the 2D gap is not the missing dimension.
validation_case(lobovsky_3d        lobovsky      lobovsky_3d_ci.toml           120)
