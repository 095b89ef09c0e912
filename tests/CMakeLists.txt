find_library(CMOCKA_LIB cmocka REQUIRED)
# A test program NAME.c (and the sources ARGN) on the static library and cmocka.
function(jn_test_program name)
  add_executable(${name} ${name}.c ${ARGN})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests)
  target_compile_options(${name} PRIVATE ${JOUNCE_WARNINGS})
  target_link_libraries(${name} PRIVATE jounce_static ${CMOCKA_LIB})
endfunction()
# ... run as the test NAME.
function(jn_add_test name)
  jn_test_program(${name} ${ARGN})
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "CMOCKA_MESSAGE_OUTPUT=stdout")
endfunction()
# A command-line test: tests/cli/NAME.sh on the program (and ARGN), as cli_NAME.
function(jn_add_cli name)
  add_test(NAME cli_${name} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/${name}.sh $<TARGET_FILE:jounce> ${ARGN})
endfunction()
# A peer check: tests/peer/SCRIPT.py by the system Python (it has NumPy and SciPy; the python3
# first on PATH may not) on the program and ARGN, as the test NAME.
function(jn_add_peer name script)
  add_test(NAME ${name} COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/peer/${script}.py
                                $<TARGET_FILE:jounce> ${ARGN})
endfunction()
jn_add_test(test_laws)
jn_add_test(test_kernel)
# The specialised flow (models/mech_fast.c) and the pre-decoded energy against the general
# kernel, exactly, on every preset, law form, random networks and wide branches.
jn_add_test(test_mech_fast)
# Elements with several guards: layout, names, values, the law of each state of its guards.
jn_add_test(test_guards)
# Bump and rebound stops: force, potential, Jacobian on both sides, energy conservation.
jn_add_test(test_stops)
jn_add_test(test_semiactive)
# Rigid stops and dry friction against closed forms (Coulomb oscillator, the dropped mass with
# its Zeno accumulation), held-branch modes and projector.
jn_add_test(test_hybrid)
# Multi-stage valve dampers: closed form, knees, Jacobian per stage, energy balance.
jn_add_test(test_valve)
jn_add_test(test_law_keys)
# Anti-roll bars (closed-form roll, heave modes unchanged), combinations, the quarter car tyre.
jn_add_test(test_antiroll)
jn_add_test(test_events)
# Crossings inside one step (a guard out and back): closed form, and the benchmark's chain
jn_add_test(test_crossings ${PROJECT_SOURCE_DIR}/bench/cases.c)
# The CSV writers' fast %.15g against the C library's
jn_add_test(test_numfmt ${PROJECT_SOURCE_DIR}/cli/numfmt.c)
# The event core's numerics: guards at zero, the guard band, the chattering verdicts, warnings.
jn_add_test(test_numerics)
# The one small dense solver (core/dense.c): against LAPACK's dgesv, Cramer, singular and
# near-singular matrices, and the drop policy of redundant constraints.
jn_add_test(test_dense)
target_link_libraries(test_dense PRIVATE ${LAPACKE_LIB} ${LAPACK_LIBRARIES})
jn_add_test(test_models)
jn_add_test(test_alloc)
jn_add_test(test_threads)
find_package(Threads REQUIRED)
target_link_libraries(test_threads PRIVATE Threads::Threads)

# The command line: every bad input gives its message and exit status 2.
jn_add_cli(bad_inputs)
# The issue's acceptance run against an independent closed form (SciPy expm + Brent).
# every command at 31, 64 and 200 piecewise dampers, against NumPy/SciPy
jn_add_peer(peer_wide_branches wide_branches)
add_test(NAME peer_quarter_pwl_events
         COMMAND sh -c "$0 simulate --model quarter-car-pwl --ic x1=0.05 --t-end 3 --events ev_pwl.csv && /usr/bin/python3 $1 ev_pwl.csv 0.05 3 1e-8"
                 $<TARGET_FILE:jounce> ${CMAKE_CURRENT_SOURCE_DIR}/peer/quarter_pwl_events.py)
jn_add_test(test_full_car)
jn_add_test(test_modes)
jn_add_test(test_nnm)
# these call LAPACK themselves for their independent checks; the library loads its own on demand
target_link_libraries(test_nnm PRIVATE ${LAPACKE_LIB} ${LAPACK_LIBRARIES})
jn_add_cli(compare)
# Sweeps: threads, failures, kill and resume, and (in an MPI build) mpirun -n 2 vs serial.
# The skeleton and nnm jobs against closed forms (a soft stop's piecewise-linear oscillator, the
# in-phase NNM of a symmetric chain), threads and (MPI build) mpirun -n 2 byte for byte.
# The second program argument is the one mpirun starts: given, the scripts run the MPI cases.
if(JOUNCE_MPI)
  set(JN_MPI_JOUNCE $<TARGET_FILE:jounce>)
endif()
jn_add_cli(sweep ${JN_MPI_JOUNCE})
jn_add_peer(peer_sweep_modes sweep_modes ${JN_MPI_JOUNCE})
# Issue 11, model loading: colliding names, units against the quantity, non-regular model
# inputs, indented keys, stated limits, a 10^4-element network.
jn_add_cli(model_inputs)
# Issue 12 item 4: no files of cli/ call each other in a circle (nm on the program's objects).
add_test(NAME cli_call_cycles COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/call_cycles.py
                                      "$<TARGET_OBJECTS:jounce>" COMMAND_EXPAND_LISTS)
# Faults: full disk, read-only directory, failing run over an old file, SIGINT and SIGTERM.
jn_add_cli(faults)
# Outputs as a class (issue 11): links, stdout and devices, collisions, results committed
# together, stdout write errors, row bounds, every fatal signal, one-line errors.
jn_add_cli(outputs)
# The command layer (issue 12 item 4): one integer parser, --json [FILE], shared names.
jn_add_cli(options)
jn_add_cli(warnings)
jn_add_test(test_skeleton)
# forced response: closed forms, finite-difference monodromy, saltation with and without a reset
jn_add_test(test_frc)
# The mode-analysis commands end to end (modes, nnm, rom, skeleton) and their bad inputs.
jn_add_cli(modes)
# NNM files read back: what `jounce nnm --json` writes evaluates to the library's manifold.
jn_test_program(test_nnm_file)
add_test(NAME nnm_file_full_car
         COMMAND sh -c "$0 nnm --model full-car --nnm 1 --order 5 --json t_full.json > /dev/null && $1 t_full.json full-car 5"
                 $<TARGET_FILE:jounce> $<TARGET_FILE:test_nnm_file>)
add_test(NAME nnm_file_all_branches
         COMMAND sh -c "$0 nnm --model quarter-car-pwc --all-branches --order 7 --json t_qc.json > /dev/null && $1 t_qc.json quarter-car-pwc 7"
                 $<TARGET_FILE:jounce> $<TARGET_FILE:test_nnm_file>)
# Switching analysis: the table, projection and time-to-settle against closed forms and direct
# evaluation; the "Done when" runs against an independent SciPy integration (the NNM
# coefficients are the only shared data).
jn_add_test(test_settle)
target_link_libraries(test_settle PRIVATE ${LAPACKE_LIB} ${LAPACK_LIBRARIES})
jn_add_peer(peer_settle_quarter_pwl settle_check --model quarter-car-pwl --nnm 1 --amp 0.05)
jn_add_peer(peer_settle_quarter_pwc settle_check --model quarter-car-pwc --nnm 1 --amp 0.02 --order 7)
jn_add_peer(peer_settle_full_pwl settle_check --model full-car-pwl --nnm 1 --amp 0.05 --all-consistent --t-end 1.5)
# at tol 0.2 the full car settles after some switches, so the taus themselves are compared
jn_add_peer(peer_settle_full_pwl_tol settle_check --model full-car-pwl --nnm 1 --amp 0.05 --tol 0.2 --all-consistent --t-end 1.5)
jn_add_test(test_limits)
jn_add_cli(limits)
jn_add_cli(settle)
jn_add_test(test_nnm_param)
target_link_libraries(test_nnm_param PRIVATE ${LAPACKE_LIB} ${LAPACK_LIBRARIES})
# jounce nnm --method parametrisation end to end (JSON keys, the check, bad inputs).
jn_add_cli(nnm_param)
# LAPACK on demand: a simulation leaves it unloaded, an analysis loads it on one BLAS thread.
jn_add_test(test_lapack)
target_link_libraries(test_lapack PRIVATE ${CMAKE_DL_LIBS})
# The same from the command line, and under `ulimit -v` (issue 11 item 14): no hang.
# And what else the program loads at start-up (JOUNCE_STATIC_DEPS: SUNDIALS, KLU, inih static).
jn_add_cli(blas)
set(JOUNCE_BLAS_ENV)
if(JOUNCE_SANITIZE)
  list(APPEND JOUNCE_BLAS_ENV JOUNCE_ASAN=1)
endif()
if(JOUNCE_STATIC_DEPS)
  list(APPEND JOUNCE_BLAS_ENV JOUNCE_STATIC_DEPS=1)
endif()
if(JOUNCE_GOMP_ARCHIVE)
  list(APPEND JOUNCE_BLAS_ENV JOUNCE_STATIC_GOMP=1)
endif()
if(JOUNCE_BLAS_ENV)
  set_tests_properties(cli_blas PROPERTIES ENVIRONMENT "${JOUNCE_BLAS_ENV}")
endif()
# libjounce.so exports exactly the functions include/jounce/*.h declares with JN_API.
add_test(NAME public_symbols
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/public_symbols.py
                 ${PROJECT_SOURCE_DIR}/include $<TARGET_FILE:jounce_shared>)
# A user's program: only include/ on the path, only jounce/jounce.h included, the shared library.
add_executable(umbrella umbrella.c)
target_compile_options(umbrella PRIVATE ${JOUNCE_WARNINGS} -Werror=implicit-function-declaration)
target_link_libraries(umbrella PRIVATE jounce_shared m)
add_test(NAME umbrella COMMAND umbrella)
# Issue 11 items 10, 11, 16: a guard at zero by symmetry against an independent SciPy
# integration; warnings, the chattering watch and the guard band from the command line.
jn_add_peer(peer_symmetric_duffing symmetric_duffing)
jn_add_cli(numerics)
jn_add_test(test_road)
# Output quantities, the [road] model section and the ride run against closed forms.
jn_add_test(test_outputs)
jn_add_test(test_drive)
target_link_libraries(test_road PRIVATE Threads::Threads)
add_executable(road_dump road_dump.c)
target_compile_options(road_dump PRIVATE ${JOUNCE_WARNINGS})
target_link_libraries(road_dump PRIVATE jounce_static)
add_test(NAME peer_road_psd
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/peer/road_psd.py $<TARGET_FILE:road_dump>)
jn_add_test(test_ride)
# Issue 14: models on a road -- simulate --road/--speed against an independent SciPy
# integration (linear to 1e-7 m, piecewise-linear switch times to 1e-8 s), and the CLI's errors.
jn_add_peer(peer_road_bump road_bump)
# Issue 14: a file road with knots every 0.1 m, and the full car over a pothole on one side
# (the rear wheels (l1 + l2) / v later), against independent SciPy integrations.
jn_add_peer(peer_road_file road_file)
jn_add_peer(peer_road_full_car road_full_car)
# jounce ride: bad input, the figures against the static load, the series and the body point.
jn_add_cli(ride)
jn_add_cli(road)
# Stops, valves, anti-roll bars, the quarter car tyre (issue 15): bad keys, events, show.
jn_add_cli(laws)
# Issue 15 items 1, 4, 7: the quarter car with stops, with a valve damper, with a unilateral
# tyre over a half-sine bump, against SciPy event integrations: 1e-7 m, switch times 1e-8 s.
jn_add_peer(peer_laws_quarter laws_quarter)
# Issue 15 item 6: the quarter car over an ISO 8608 class C road at 20 m/s, passive and with
# switched semi-active dampers, against the exact (matrix-exponential) solution of the hybrid
# system with its own event location: 1e-7 m, switch times 1e-8 s.
jn_add_peer(peer_semiactive_passive semiactive_road $<TARGET_FILE:road_dump> passive)
# The ride table and figure of docs/semiactive.md (docs/tools/semiactive.sh) run this helper.
add_executable(ride_figures ${PROJECT_SOURCE_DIR}/docs/tools/ride_figures.c)
target_compile_options(ride_figures PRIVATE ${JOUNCE_WARNINGS})
target_link_libraries(ride_figures PRIVATE jounce_static)
jn_add_cli(semiactive)
foreach(law skyhook groundhook clipped-skyhook)
  jn_add_peer(peer_semiactive_${law} semiactive_road $<TARGET_FILE:road_dump> ${law})
endforeach()
# Issue 15 item 8: linear modes of branches where on-off dampers slide, against the finite
# eigenvalues of the constrained system's descriptor pencil (SciPy QZ) and the closed forms of
# the quarter car (skyhook: the wheel hop alone; groundhook: zeros); and their NNMs (both
# methods) against the pencil's invariant planes, the residual on the script's own sliding flow
# (A^(K+2) with a cubic spring) and SciPy-shot periodic orbits (the backbone).
jn_add_peer(peer_slide_modes slide_modes)
# Figures: no user text runs in gnuplot, the runner's time-out and empty-output checks, units on
# every axis, skeleton methods that return no point (issue 11 items 2, 3; issue 12 item 5).
jn_add_cli(plots)
# The docs quote jounce: their command outputs and figures are rerun and compared.
add_test(NAME docs_check COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/docs_check.sh $<TARGET_FILE:jounce> ${PROJECT_SOURCE_DIR}
         ${JOUNCE_MPI} ${JOUNCE_PYTHON} outputs)
# The numbers in the text of docs/ and README.md's commands (docs/tools/check_docs.py "check:
# prose" and "check: run"), beside docs_check so that ctest -j runs them in parallel.
add_test(NAME docs_check_prose COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/docs_check.sh $<TARGET_FILE:jounce>
         ${PROJECT_SOURCE_DIR} ${JOUNCE_MPI} ${JOUNCE_PYTHON} prose)
# The checker itself can fail: a stale number, a number the text does not hold, a command that
# does not run, an unchecked block (and --update repairs the first).
add_test(NAME docs_check_self COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/docs_check_self.sh $<TARGET_FILE:jounce>
         ${PROJECT_SOURCE_DIR})
# Issue 11 (docs): the mass dropped onto a floor of docs/models.md, every impact and the
# accumulation time of the bounces against the closed-form series (1e-8 s).
jn_add_peer(peer_zeno_drop zeno_drop)
# Issue 15 items 2-3: two dry-friction elements that stick at different times and slip again,
# against a SciPy event integration in reduced coordinates (switch times 1e-8 s, 1e-7 m).
jn_add_peer(peer_friction_chain friction_chain)
# Issues 15/12, one constrained-flow layer: on-off skyhook with dry friction (a payload whose
# mount sticks while the skyhook slides: both forces solved together) and with a rigid bump
# stop, over ISO 8608 class C, against the exact solution of the hybrid system (1e-7 m, 1e-8 s).
jn_add_cli(constraint)
jn_add_peer(peer_constraint_mixed constraint_mixed $<TARGET_FILE:road_dump>)
# Issues 12/15: rigid stops, dry friction and on-off skyhook beyond 30 branch bits (16, 32 and
# 100 dropped masses: 32, 64 and 200 bits; 16 Coulomb oscillators; 11 skyhook quarter cars: 33
# guards), every decoupled copy against its own closed form or exact solution.
jn_add_peer(peer_wide_hybrid wide_hybrid $<TARGET_FILE:road_dump>)
# Issue 15 items 2, 3, 8 on the command line: keys and refusals, the closed forms through
# simulate --events, held-branch modes, the NNM analyses that do not apply.
jn_add_cli(hybrid)
# Forced response (issue 16): bad inputs, the linear method against the closed form, --force;
# the shooting curve against long time integration (SciPy) at ten frequencies; the folds
# against an independent harmonic balance and the jumps of slow sweeps.
jn_add_cli(frc)
jn_add_peer(peer_frc_longtime frc_longtime)
jn_add_peer(peer_frc_folds frc_folds)
jn_add_peer(peer_frc_rom frc_rom)
jn_add_peer(peer_frc_subharmonic frc_subharmonic)
# The longest tests start first (a fresh build has no timing data for ctest to order by), so that
# with -j2 they overlap the many short ones instead of running alone at the end.
set_tests_properties(docs_check docs_check_prose cli_plots peer_frc_folds cli_options PROPERTIES COST 1000)
