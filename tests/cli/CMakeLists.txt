# Tests of the `unisph` command line (label cli; the ParaView one: label io). Bad input: one
# test per class, checking the exit code and the message (expect.sh). Runs: end to end on CI
# cases, checked by check_run.py. Runs use one OpenMP thread each: ctest runs two tests at
# once, and two processes spinning two threads each on two cores run 10-20x slower.
# Without the CLI or Python the suite is not registered; the failing test cli.missing_tools
# says what is missing instead (cmake/UnisphTesting.cmake).
unisph_require_tools(cli have_tools CLI PYTHON)
if(NOT have_tools)
  return()
endif()

set(cli_dir "${CMAKE_CURRENT_SOURCE_DIR}")
set(cases "${cli_dir}/cases")
set(work "${CMAKE_CURRENT_BINARY_DIR}/work")
set(unisph $<TARGET_FILE:unisph_cli>)
set(one_thread OMP_NUM_THREADS=1)

# cli_expect(<name> <rc> <pattern>... -- <unisph arguments>...)
function(cli_expect name)
  unisph_add_test(NAME cli.${name} COMMAND bash "${cli_dir}/expect.sh" ${ARGN}
                  LABELS cli TIMEOUT 30 WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}"
                  ENVIRONMENT ${one_thread})
endfunction()

set(case_closing "unisph: [0-9]+ errors? in case file; nothing was run\\.")

# ---- usage -------------------------------------------------------------------------------
cli_expect(usage.no_command 2 "missing command" "Try 'unisph --help'" -- ${unisph})
cli_expect(usage.unknown_command 2 "unknown command 'simulate'; valid: run, check" -- ${unisph} simulate x.toml)
cli_expect(usage.unknown_option 2 "unknown option '--frobnicate' for 'run'" "Try 'unisph --help'"
           -- ${unisph} run --frobnicate "${cases}/tiny_2d.toml")
cli_expect(usage.no_case_file 2 "'run' needs a case file" -- ${unisph} run -q)
cli_expect(usage.missing_value 2 "option '-o' needs a value" -- ${unisph} run "${cases}/tiny_2d.toml" -o)
cli_expect(usage.bad_threads 2 "--threads needs a whole number" -- ${unisph} run --threads zero "${cases}/tiny_2d.toml")
cli_expect(usage.bad_end_time 2 "--end-time needs a positive number" -- ${unisph} run -e -1 "${cases}/tiny_2d.toml")
cli_expect(usage.bad_set 2 "--set needs KEY=VALUE" -- ${unisph} check --set solver.method "${cases}/tiny_2d.toml")
cli_expect(usage.run_option_for_check 2 "'-o/--output' is not an option of 'check'"
           -- ${unisph} check -o d "${cases}/tiny_2d.toml")
cli_expect(usage.help 0 "^usage: unisph run CASE.toml" "Exit codes: 0 ok, 1 simulation failure" -- ${unisph} --help)
cli_expect(usage.version 0 "^unisph [0-9]+\\.[0-9]+\\.[0-9]+$" -- ${unisph} --version)

# (No unbalanced brackets in patterns: CMake's list splitting treats [ ] specially.)
# ---- case errors: exit 2, the file:line, what is wrong, what is valid --------------------
cli_expect(case.syntax_error 2 "syntax_error\\.toml:5: syntax error" "expected value" "${case_closing}"
           -- ${unisph} run "${cases}/syntax_error.toml" -o work/syntax_error)
cli_expect(case.wrong_type 2 "wrong_type\\.toml:7: particles\\.spacing: expected a number, got string" "${case_closing}"
           -- ${unisph} run "${cases}/wrong_type.toml" -o work/wrong_type)
cli_expect(case.unknown_key 2 "unknown_key\\.toml:[0-9]+: output\\.evry: unknown key \\(did you mean \"every\"\\?\\)"
           "${case_closing}" -- ${unisph} check "${cases}/unknown_key.toml")
cli_expect(case.unknown_method 2
           "unknown_method\\.toml:[0-9]+: solver\\.method: unknown value \"dfsp\"; valid: iisph, dfsph, iisph-ric"
           "${case_closing}" -- ${unisph} run "${cases}/unknown_method.toml" -o work/unknown_method)
# A spacing far too fine: refused before anything is allocated (it ran out of memory after a
# minute of silence): past what an Index counts as a case error, past this machine's memory at
# the start of the run.
cli_expect(case.too_many_particles 2 "particles\\.spacing: 1e-05 gives about [0-9.e+]+ fluid particles, more than a run can count"
           -- ${unisph} check "${cases}/tiny_2d.toml" --set particles.spacing=1e-5)
cli_expect(run.memory_refused 2 "invalid setup: the blocks hold about .* fluid particles, the walls about .* samples and the domain about .* neighbour-grid cells at particles\\.spacing 3e-05, which need at least .* GiB; this machine has"
           -- ${unisph} run "${cases}/tiny_2d.toml" -o work/memory_refused --set particles.spacing=3e-5)
# An extent the neighbour grid cannot count (issue 17: the lid got no samples, exit 0).
cli_expect(case.domain_too_large 2 "--set domain\\.max: the domain .* needs about [0-9.e+]+ neighbour-grid cells"
           "${case_closing}" -- ${unisph} check "${PROJECT_SOURCE_DIR}/cases/lid_driven_cavity_2d_ci.toml"
           "--set=domain.max=[1.0, 9223372036854775807]")
cli_expect(case.max_iterations_bound 2 "solver\\.max_iterations: 100000000 is outside \\[2, 100000\\]"
           "${case_closing}" -- ${unisph} check "${PROJECT_SOURCE_DIR}/cases/taylor_green_2d_ci.toml"
           --set solver.max_iterations=100000000)
cli_expect(case.check_memory_refused 2 "invalid setup: the blocks hold about .* fluid particles, .* which need at least .* GiB; this machine has"
           -- ${unisph} check "${cases}/tiny_2d.toml" --set particles.spacing=3e-5)
cli_expect(case.out_of_range 2 "out_of_range\\.toml:[0-9]+: solver\\.omega: 1\\.4 is outside \\(0, 1"
           "${case_closing}" -- ${unisph} check "${cases}/out_of_range.toml")
cli_expect(case.fluid_outside_domain 2 "fluid_outside\\.toml:[0-9]+: block.0.\\.max: .* is outside the domain"
           "unisph: 2 errors in case file; nothing was run\\." -- ${unisph} run "${cases}/fluid_outside.toml" -o work/fluid_outside)
cli_expect(case.missing_file 2 "no_such_case\\.toml: case file not found" "${case_closing}"
           -- ${unisph} run "${cases}/no_such_case.toml" -o work/missing)
cli_expect(case.bad_override 2 "--set solver\\.methd: unknown key \\(did you mean \"method\"\\?\\)" "${case_closing}"
           -- ${unisph} check "${cases}/tiny_2d.toml" --set solver.methd=dfsph)
cli_expect(case.field_for_method 2
           "output\\.fields: \"pressure_divergence\" does not exist for method iisph; valid for iisph: "
           "${case_closing}" -- ${unisph} check "${cases}/tiny_2d.toml" "--set=output.fields=[\"pressure_divergence\"]")
cli_expect(case.divergence_min_iterations 2
           "solver\\.divergence_min_iterations: 0 must be >= 1" "${case_closing}"
           -- ${unisph} check "${cases}/tiny_2d.toml" --set solver.method=dfsph --set solver.divergence_min_iterations=0)
cli_expect(case.divergence_min_iterations_method 2
           "solver\\.divergence_min_iterations: is used by method dfsph only" "${case_closing}"
           -- ${unisph} check "${cases}/tiny_2d.toml" --set solver.divergence_min_iterations=1)
# Nothing is written for a bad case: the output directory is not even created.
cli_expect(case.nothing_written --absent work/not_created 2 "${case_closing}"
           -- ${unisph} run "${cases}/out_of_range.toml" -o work/not_created)

# ---- I/O errors: exit 3 with the path (tests run as root: a path under a regular file) -----
cli_expect(io.unwritable_output --touch work/a_file 3
           "cannot create output directory 'work/a_file/sub': Not a directory" "nothing was run"
           -- ${unisph} run "${cases}/tiny_2d.toml" -o work/a_file/sub)

# ---- a simulation failure: exit 1, the particle named, the frames before it kept ---------
# A fixed step of 0.1 s (CFL ~ 10) throws particles through the walls at the third step.
cli_expect(run.simulation_failure 1 "simulation failed: particle [0-9]+ \\(index [0-9]+\\): position .* is outside"
           "unisph: the [0-9]+ frames written before the failure are in work/sim_failure/"
           -- ${unisph} run "${cases}/tiny_2d.toml" -o work/sim_failure --set time.dt_fixed=0.1 --set time.reject_steps=false --set time.end=1 -q)

# ---- output intervals far below the step: a frame (a probe row) every step, not a spin -----
# Issue 17, item 3: output.every = 1e-15 counted the schedule up one interval at a time
# (~1e13 increments per step here) and never finished.
cli_expect(run.tiny_intervals 0 "completed: [0-9]+ steps to t = 0\\.02 s" --
           ${unisph} run "${cases}/tiny_2d.toml" -o work/tiny_intervals --set output.every=1e-15
           --set probes.every=1e-300 --end-time 0.02)

# ---- runs --------------------------------------------------------------------------------
set(py "${UNISPH_PYTHON}")
unisph_add_test(NAME cli.run.dam_break_2d_ci
  COMMAND bash "${cli_dir}/run_case.sh" ${unisph} ${py} "${work}/dam_break_2d_ci"
          --probes --method iisph --solves 1 --end-time 0.7
          -- "${PROJECT_SOURCE_DIR}/cases/dam_break_2d_ci.toml" -q
  LABELS cli TIMEOUT 60 ENVIRONMENT ${one_thread})
unisph_add_test(NAME cli.run.set_method_dfsph
  COMMAND bash "${cli_dir}/run_case.sh" ${unisph} ${py} "${work}/set_dfsph"
          --probes --method dfsph --solves 2
          -- "${PROJECT_SOURCE_DIR}/cases/hydrostatic_2d_ci.toml" --set solver.method=dfsph -e 0.3 -q
  LABELS cli TIMEOUT 60 ENVIRONMENT ${one_thread})
# --end-time takes effect, and --threads wins over OMP_NUM_THREADS.
unisph_add_test(NAME cli.run.end_time
  COMMAND bash "${cli_dir}/run_case.sh" ${unisph} ${py} "${work}/end_time"
          --end-time 0.05 --threads 1
          -- "${cases}/tiny_2d.toml" --end-time 0.05 --threads 1
  LABELS cli TIMEOUT 60 ENVIRONMENT OMP_NUM_THREADS=2)
# Probes with known answers (check_probes.py): the probes recomputed from a frame, the Shepard
# water gauge against a splash particle, and (iisph-ric, the least noisy) a wall sensor on a
# column at rest against rho g depth.
unisph_add_test(NAME cli.run.probes
  COMMAND ${py} "${cli_dir}/check_probes.py" --unisph ${unisph} --case "${cases}/probes_column.toml"
          --out "${work}/probes" --method iisph
  LABELS cli TIMEOUT 60 ENVIRONMENT ${one_thread})
unisph_add_test(NAME cli.run.probes_hydrostatic
  COMMAND ${py} "${cli_dir}/check_probes.py" --unisph ${unisph} --case "${cases}/probes_column.toml"
          --out "${work}/probes_hydrostatic" --method iisph-ric --hydrostatic
  LABELS cli TIMEOUT 60 ENVIRONMENT ${one_thread})
unisph_add_test(NAME cli.run.sigint
  COMMAND bash "${cli_dir}/stop_signal.sh" ${unisph} ${py} "${work}/sigint" INT 1.5
          "${PROJECT_SOURCE_DIR}/cases/lid_driven_cavity_2d_ci.toml" --end-time 100
  LABELS cli TIMEOUT 60 ENVIRONMENT ${one_thread})
unisph_add_test(NAME cli.run.sigterm
  COMMAND bash "${cli_dir}/stop_signal.sh" ${unisph} ${py} "${work}/sigterm" TERM 1.0
          "${PROJECT_SOURCE_DIR}/cases/lid_driven_cavity_2d_ci.toml" --end-time 100 -q
  LABELS cli TIMEOUT 60 ENVIRONMENT ${one_thread})

unisph_add_test(NAME cli.run.sighup
  COMMAND bash "${cli_dir}/stop_signal.sh" ${unisph} ${py} "${work}/sighup" HUP 1.0
          "${PROJECT_SOURCE_DIR}/cases/lid_driven_cavity_2d_ci.toml" --end-time 100 -q
  LABELS cli TIMEOUT 60 ENVIRONMENT ${one_thread})
# A signal inside a solve that would take minutes (1e5 iterations to 1e-14): the step is
# undone and the run stops within 5 s (it ignored SIGINT for over a minute, issue 17). Relaxed
# Jacobi (with solver.chebyshev the first steps' solves converge and nothing is left to interrupt).
unisph_add_test(NAME cli.run.sigint_in_solve
  COMMAND bash "${cli_dir}/stop_signal.sh" ${unisph} ${py} "${work}/sigint_in_solve" INT 1.5
          "${PROJECT_SOURCE_DIR}/cases/taylor_green_2d_ci.toml" -q
          --set solver.max_iterations=100000 --set solver.tolerance=1e-14 --set solver.chebyshev=false
  LABELS cli TIMEOUT 60 ENVIRONMENT ${one_thread} STOP_WITHIN=5)
# A blow-up that stays finite (one 1 s step of a periodic box) fails with exit 1 and says so:
# it reported "completed" at a mean density error of 147 % (issue 17).
cli_expect(run.blowup 1 "simulation failed: blow-up at step 1 .*the mean density error 1\.4.* exceeds 0\.5"
           -- ${unisph} run "${PROJECT_SOURCE_DIR}/cases/taylor_green_2d_ci.toml" -q -o work/blowup
           --set time.dt_fixed=1.0 --set time.reject_steps=false)
# Checkpoint and restart (issue 17): a run continued from a checkpoint (a copy of the run's
# directory, on 2 threads; and after SIGINT) is the uninterrupted run, bit for bit; truncated,
# damaged and foreign checkpoints are refused with exit 2 (check_restart.py).
foreach(method IN ITEMS iisph dfsph iisph-ric)
  unisph_add_test(NAME cli.run.restart.${method}
    COMMAND ${py} "${cli_dir}/check_restart.py" --unisph ${unisph} --case "${PROJECT_SOURCE_DIR}/cases/dam_break_2d_ci.toml"
            --work "${work}/restart_${method}" --end 1 --set solver.method=${method}
    LABELS cli TIMEOUT 120 ENVIRONMENT ${one_thread})
endforeach()
unisph_add_test(NAME cli.run.restart_3d
  COMMAND ${py} "${cli_dir}/check_restart.py" --unisph ${unisph} --case "${PROJECT_SOURCE_DIR}/cases/dam_break_3d_ci.toml"
          --work "${work}/restart_3d" --end 0.3 --set solver.method=dfsph
  LABELS cli TIMEOUT 120 ENVIRONMENT ${one_thread})
unisph_add_test(NAME cli.run.restart_hdf5
  COMMAND ${py} "${cli_dir}/check_restart.py" --unisph ${unisph} --case "${PROJECT_SOURCE_DIR}/cases/dam_break_2d_ci.toml"
          --work "${work}/restart_hdf5" --end 1 "--set=output.formats=[\"vtk\", \"hdf5\"]"
  LABELS cli TIMEOUT 120 ENVIRONMENT ${one_thread})
unisph_add_test(NAME cli.run.restart_after_sigint
  COMMAND ${py} "${cli_dir}/check_restart.py" --unisph ${unisph} --case "${PROJECT_SOURCE_DIR}/cases/dam_break_2d_ci.toml"
          --work "${work}/restart_sigint" --end 12 --signal-after 1.0
  LABELS cli TIMEOUT 180 ENVIRONMENT ${one_thread})
# A full disk during an HDF5 run: exit 3, the frame's error first, the frame count right; it
# crashed in HDF5's exit handler (SIGSEGV, exit 139) after reporting the error.
unisph_add_test(NAME cli.run.disk_full_hdf5
  COMMAND bash "${cli_dir}/disk_full.sh" ${unisph} "${work}/disk_full" 250
          "${PROJECT_SOURCE_DIR}/cases/dam_break_2d_ci.toml" -e 0.7
  LABELS cli TIMEOUT 60 ENVIRONMENT ${one_thread})
unisph_add_test(NAME cli.run.same_output_dir
  COMMAND bash "${cli_dir}/same_output_dir.sh" ${unisph} ${py} "${work}/same_output_dir"
          "${PROJECT_SOURCE_DIR}/cases/lid_driven_cavity_2d_ci.toml" --end-time 100
  LABELS cli TIMEOUT 60 ENVIRONMENT ${one_thread})
unisph_add_test(NAME cli.run.sigkill_csv_whole
  COMMAND bash "${cli_dir}/kill_run.sh" ${unisph} ${py} "${work}/sigkill_csv" 0.3
          "${PROJECT_SOURCE_DIR}/cases/lid_driven_cavity_2d_ci.toml" --end-time 100 --set output.every=0.02
  LABELS cli TIMEOUT 60 ENVIRONMENT ${one_thread})
# The progress lines go to a pipe that closes after the first line (issue 17, item 10).
unisph_add_test(NAME cli.run.closed_pipe
  COMMAND bash "${cli_dir}/pipe_closed.sh" ${unisph} ${py} "${work}/closed_pipe"
          "${PROJECT_SOURCE_DIR}/cases/dam_break_2d_ci.toml" --end-time 0.3
  LABELS cli TIMEOUT 60 ENVIRONMENT ${one_thread})

# ---- ParaView reads a run (label io) -----------------------------------------------------
unisph_add_test(NAME cli.paraview_opens_run
  COMMAND bash "${cli_dir}/paraview.sh" ${unisph} ${py} "pvpython=${UNISPH_PVPYTHON}"
          "${PROJECT_SOURCE_DIR}/tests/io/check_paraview.py" "${work}/paraview"
          velocity,density,pressure,id,acceleration,pressure_density,neighbors,a_ii
          "${PROJECT_SOURCE_DIR}/cases/dam_break_2d_ci.toml" --end-time 0.2
          "--set=output.fields=[\"acceleration\",\"pressure_density\",\"neighbors\",\"a_ii\"]"
  LABELS io TIMEOUT 300 ENVIRONMENT ${one_thread})
