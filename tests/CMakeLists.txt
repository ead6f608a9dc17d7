find_package(GTest REQUIRED)
include(GoogleTest)

function(demcal_test name label)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE demcal_cli GTest::gtest GTest::gtest_main)
  demcal_warnings(${name})
  demcal_light_optimisation(${name})
  # Passive OpenMP waiting: tests run side by side, and spinning threads would starve each other.
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60
                       ENVIRONMENT OMP_WAIT_POLICY=PASSIVE
                       WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
endfunction()

# The unit tests, one binary built in unity batches (cmake/compile_time.cmake: the sources
# share their headers' template instantiations, which is most of their compile time): the DEM
# core's pieces, the codecs, the solvers and methods on analytic simulators, the study, the closing loop's pieces
# (ledger, bounded least squares, response surfaces, profile interval), the structural
# candidate effects on small DEM cases, and the numerical faults that end a run.
set(UNIT_TEST_SOURCES
    dem/measure_test.cpp
    dem/cell_grid_test.cpp
    dem/walls_test.cpp
    dem/determinism_test.cpp
    dem/spatial_order_test.cpp
    dem/lanes_test.cpp
    calibrate/simulate_job_test.cpp
    dem/shapes_test.cpp
    calibrate/data_test.cpp
    calibrate/cache_test.cpp
    calibrate/solvers_test.cpp
    calibrate/methods_test.cpp
    calibrate/replay_test.cpp
    calibrate/study_test.cpp
    calibrate/distributions_test.cpp
    calibrate/calibrate_job_test.cpp
    diagnose/ledger_test.cpp
    diagnose/bounded_lsq_test.cpp
    diagnose/response_surface_test.cpp
    diagnose/profile_interval_test.cpp
    diagnose/loop_test.cpp
    dem/cohesion_test.cpp
    calibrate/numerical_fault_test.cpp
    calibrate/effects_test.cpp
    )
list(TRANSFORM UNIT_TEST_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
demcal_unity_sources(unit_batches ${PROJECT_SOURCE_DIR} unit_tests 6 ${UNIT_TEST_SOURCES})
demcal_test(unit_tests unit ${UNIT_TEST_SOURCES} ${unit_batches})
demcal_test(verify_test verify dem/verify_test.cpp)
demcal_test(cli_test integration calibrate/cli_test.cpp)
target_compile_definitions(cli_test PRIVATE DEMCAL_BINARY="$<TARGET_FILE:demcal>")
add_dependencies(cli_test demcal)

# The service: a real `demcal serve` on a loopback port, driven over HTTP (tests/api), and the
# status page in headless Chromium (tests/browser, driven by playwright-core from npm).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
foreach(cls ServiceTest ResumeTest StudyTest)
  add_test(NAME api.${cls} COMMAND ${Python3_EXECUTABLE} -m unittest -v test_service.${cls}
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/api)
  set_tests_properties(api.${cls} PROPERTIES LABELS api TIMEOUT 900
                       ENVIRONMENT "DEMCAL_BIN=$<TARGET_FILE:demcal>;OMP_WAIT_POLICY=PASSIVE")
endforeach()
add_test(NAME browser.status_page COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/browser/run_page_test.py)
set_tests_properties(browser.status_page PROPERTIES LABELS browser TIMEOUT 900
                     ENVIRONMENT "DEMCAL_BIN=$<TARGET_FILE:demcal>;DEMCAL_SCREENSHOT=${PROJECT_BINARY_DIR}/browser-test.png;OMP_WAIT_POLICY=PASSIVE")
# The study renderer's data shaping on its hand-written fixture, in node (no browser, no server).
add_test(NAME browser.study_shape COMMAND node --test ${CMAKE_CURRENT_SOURCE_DIR}/browser/study_shape_test.mjs
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(browser.study_shape PROPERTIES LABELS browser TIMEOUT 60)

# The closing loop on the synthetic sets with a hidden effect (examples/diagnose).
foreach(t Diagnose.test_hidden_cohesion Diagnose.test_hidden_wall_rolling_friction
          Diagnose.test_hidden_effect_from_liggghts Diagnose.test_no_hidden_effect_adds_nothing Synth.test_the_example_data_are_what_synth_makes)
  add_test(NAME diagnose.${t} COMMAND ${Python3_EXECUTABLE} -m unittest -v test_diagnose.${t}
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/diagnose)
  set_tests_properties(diagnose.${t} PROPERTIES LABELS diagnose TIMEOUT 900
                       ENVIRONMENT "DEMCAL_BIN=$<TARGET_FILE:demcal>;OMP_WAIT_POLICY=PASSIVE")
endforeach()
# The three hidden-effect runs are the suite's long end-to-end runs (about 3.5, 3 and 1 minutes
# of both cores; the third on the LIGGGHTS piles of examples/diagnose/peer, whose data file is
# committed, so it needs no LIGGGHTS): `scripts/test --long` runs them, plain `scripts/test`
# leaves them out.
set_tests_properties(diagnose.Diagnose.test_hidden_cohesion diagnose.Diagnose.test_hidden_wall_rolling_friction
                     diagnose.Diagnose.test_hidden_effect_from_liggghts
                     PROPERTIES LABELS "diagnose;long")

# The service against a hostile client: the table of bad requests, the resource caps, the data
# roots, the token and browser rules, the store's start-up rules (tests/api/test_hostile.py).
foreach(cls HostileClientTest SandboxTest TokenAndBrowserTest StoreStartTest)
  add_test(NAME api.hostile.${cls} COMMAND ${Python3_EXECUTABLE} -m unittest -v test_hostile.${cls}
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/api)
  set_tests_properties(api.hostile.${cls} PROPERTIES LABELS api TIMEOUT 300
                       ENVIRONMENT "DEMCAL_BIN=$<TARGET_FILE:demcal>;OMP_WAIT_POLICY=PASSIVE")
endforeach()

# kill -9 at random moments of a calibration, five times: same result, nothing repeated, an intact database.
add_test(NAME api.KillRestartTest COMMAND ${Python3_EXECUTABLE} -m unittest -v test_kill_restart
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/api)
set_tests_properties(api.KillRestartTest PROPERTIES LABELS api TIMEOUT 900
                     ENVIRONMENT "DEMCAL_BIN=$<TARGET_FILE:demcal>;OMP_WAIT_POLICY=PASSIVE")

# The MPI task farm (docs/mpi.md) under mpirun on loopback: a small DEM calibration under 2 and 3
# ranks bit for bit against the local executor, a worker killed with SIGKILL (tests/mpi), and the
# farm's own cost per task on empty tasks (tests/mpi/farm_overhead.cpp, also a smoke test).
add_executable(mpi_farm_overhead mpi/farm_overhead.cpp)
target_link_libraries(mpi_farm_overhead PRIVATE calibrate)
demcal_warnings(mpi_farm_overhead)
execute_process(COMMAND id -u OUTPUT_VARIABLE DEMCAL_UID OUTPUT_STRIP_TRAILING_WHITESPACE)
set(DEMCAL_MPIRUN ${MPIEXEC_EXECUTABLE} --oversubscribe)
if(DEMCAL_UID STREQUAL "0")
  list(APPEND DEMCAL_MPIRUN --allow-run-as-root)
endif()
add_test(NAME mpi.farm_overhead COMMAND ${DEMCAL_MPIRUN} -np 3 $<TARGET_FILE:mpi_farm_overhead> 300 50)
set_tests_properties(mpi.farm_overhead PROPERTIES LABELS mpi TIMEOUT 60)
foreach(cls BitIdentical DeadWorker)
  add_test(NAME mpi.${cls} COMMAND ${Python3_EXECUTABLE} -m unittest -v test_mpi_farm.${cls}
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/mpi)
  set_tests_properties(mpi.${cls} PROPERTIES LABELS mpi TIMEOUT 300
                       ENVIRONMENT "DEMCAL_BIN=$<TARGET_FILE:demcal>;MPIRUN=${MPIEXEC_EXECUTABLE};OMP_WAIT_POLICY=PASSIVE")
endforeach()

# The service under mpirun -np 3: two jobs at once on one farm, bit for bit against a local
# server, their events, and a SIGTERM to rank 0 that ends the launch cleanly (tests/mpi).
add_test(NAME mpi.ServiceUnderMpirun COMMAND ${Python3_EXECUTABLE} -m unittest -v test_mpi_service
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/mpi)
set_tests_properties(mpi.ServiceUnderMpirun PROPERTIES LABELS mpi TIMEOUT 300
                     ENVIRONMENT "DEMCAL_BIN=$<TARGET_FILE:demcal>;MPIRUN=${MPIEXEC_EXECUTABLE};OMP_WAIT_POLICY=PASSIVE")

# The fuzz smoke run: 20 s per libFuzzer target (tests/fuzz, built with clang by scripts/fuzz).
add_test(NAME fuzz.smoke COMMAND ${PROJECT_SOURCE_DIR}/scripts/fuzz --smoke WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(fuzz.smoke PROPERTIES LABELS fuzz TIMEOUT 600 ENVIRONMENT "DEMCAL_BUILD_DIR=${PROJECT_BINARY_DIR}")



# Scheduling hints for a fresh build tree (ctest has no timings of its own yet, and runs the
# costliest first with -j): the measured seconds of the slow tests on 2 cores, so that they do
# not start last and leave one core idle at the end.
set_tests_properties(fuzz.smoke PROPERTIES COST 75)
set_tests_properties(diagnose.Diagnose.test_no_hidden_effect_adds_nothing PROPERTIES COST 40)
set_tests_properties(api.hostile.HostileClientTest api.KillRestartTest PROPERTIES COST 27)
set_tests_properties(diagnose.Synth.test_the_example_data_are_what_synth_makes api.ResumeTest browser.status_page
                     PROPERTIES COST 24)
