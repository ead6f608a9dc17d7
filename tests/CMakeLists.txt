find_package(GTest REQUIRED)
include(GoogleTest)

function(demcal_test name label)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE demcal_cli GTest::gtest GTest::gtest_main)
  demcal_warnings(${name})
  # Passive OpenMP waiting: tests run side by side, and spinning threads would starve each other.
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60
                       ENVIRONMENT OMP_WAIT_POLICY=PASSIVE
                       WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
endfunction()

demcal_test(measure_test unit dem/measure_test.cpp)
demcal_test(verify_test verify dem/verify_test.cpp)
demcal_test(cell_grid_test unit dem/cell_grid_test.cpp)
demcal_test(walls_test unit dem/walls_test.cpp)
demcal_test(determinism_test unit dem/determinism_test.cpp)
demcal_test(simulate_job_test unit calibrate/simulate_job_test.cpp)
demcal_test(cli_test integration calibrate/cli_test.cpp)
target_compile_definitions(cli_test PRIVATE DEMCAL_BINARY="$<TARGET_FILE:demcal>")
add_dependencies(cli_test demcal)
demcal_test(shapes_test unit dem/shapes_test.cpp)
demcal_test(data_test unit calibrate/data_test.cpp)
demcal_test(cache_test unit calibrate/cache_test.cpp)
demcal_test(solvers_test unit calibrate/solvers_test.cpp)
demcal_test(methods_test unit calibrate/methods_test.cpp)
demcal_test(replay_test unit calibrate/replay_test.cpp)
demcal_test(study_test unit calibrate/study_test.cpp)
demcal_test(distributions_test unit calibrate/distributions_test.cpp)
demcal_test(calibrate_job_test unit calibrate/calibrate_job_test.cpp)
# The closing loop's pieces (calibrate/diagnose): ledger, bounded least squares, response
# surfaces, profile interval.
demcal_test(ledger_test unit diagnose/ledger_test.cpp)
demcal_test(bounded_lsq_test unit diagnose/bounded_lsq_test.cpp)
demcal_test(response_surface_test unit diagnose/response_surface_test.cpp)
demcal_test(profile_interval_test unit diagnose/profile_interval_test.cpp)
demcal_test(loop_test unit diagnose/loop_test.cpp)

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
demcal_test(cohesion_test unit dem/cohesion_test.cpp)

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

# The fuzz smoke run: 20 s per libFuzzer target (tests/fuzz, built with clang by scripts/fuzz).
add_test(NAME fuzz.smoke COMMAND ${PROJECT_SOURCE_DIR}/scripts/fuzz --smoke WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(fuzz.smoke PROPERTIES LABELS fuzz TIMEOUT 600 ENVIRONMENT "DEMCAL_BUILD_DIR=${PROJECT_BINARY_DIR}")

# Numerical faults inside a run (NaN, a body leaving the domain, an energy blow-up) end it.
demcal_test(numerical_fault_test unit calibrate/numerical_fault_test.cpp)

# The structural candidate effects of the closing loop: fields, ranges and small DEM cases.
demcal_test(effects_test unit calibrate/effects_test.cpp)
