find_package(GTest REQUIRED)
include(GoogleTest)

# Under the sanitizers, leaks inside third-party libraries (libusb's and libgphoto2's when
# OpenCV probes its backends for a source) are suppressed by name in one file; Ferro's own are
# still errors. The `ferro` children of the CLI tests inherit the same settings.
if(FERRO_SANITIZE)
  set(FERRO_SANITIZER_ENVIRONMENT
      "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/support/lsan.supp:print_suppressions=0"
      "ASAN_OPTIONS=detect_leaks=1:strict_string_checks=1"
      "UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")
endif()

# Which suites this build has: all by default. The sanitizer pass (scripts/sanitize.sh) leaves
# out the app suite, and with it the `ferro` program and the package test that need it.
set(FERRO_KNOWN_TEST_SUITES model control mpc tasks estimation hardware firmware sim console app)
set(FERRO_TEST_SUITES "${FERRO_KNOWN_TEST_SUITES}" CACHE STRING "The test suites to build and register (tests/<suite>/)")
# A misspelt suite would leave its tests out without a word.
foreach(suite IN LISTS FERRO_TEST_SUITES)
  if(NOT suite IN_LIST FERRO_KNOWN_TEST_SUITES)
    string(REPLACE ";" ", " known "${FERRO_KNOWN_TEST_SUITES}")
    message(FATAL_ERROR "FERRO_TEST_SUITES: '${suite}' is no test suite; expected some of ${known}")
  endif()
endforeach()
if(NOT FERRO_TEST_SUITES)
  message(FATAL_ERROR "FERRO_TEST_SUITES is empty; expected some of the suites (default: all)")
endif()

# One executable per module: tests/<module>/*_test.cpp -> ferro_<module>_tests.
function(ferro_test_suite module)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*_test.cpp)
  if(NOT sources OR NOT module IN_LIST FERRO_TEST_SUITES)
    return()
  endif()
  # Every suite gets the counting operator new (support/allocation_counter.hpp) and its build
  # tree's own temporary folder (support/test_tmpdir.cpp).
  add_executable(ferro_${module}_tests ${sources} ${CMAKE_CURRENT_SOURCE_DIR}/support/allocation_counter.cpp
                                      ${CMAKE_CURRENT_SOURCE_DIR}/support/test_tmpdir.cpp)
  target_link_libraries(ferro_${module}_tests PRIVATE ${ARGN} GTest::gtest GTest::gtest_main)
  target_include_directories(ferro_${module}_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  # The sanitizers' settings come in front of the command (`cmake -E env ...`), for the test
  # discovery as for the tests: gtest_discover_tests would split a list of several variables.
  if(FERRO_SANITIZE)
    set_target_properties(ferro_${module}_tests PROPERTIES CROSSCOMPILING_EMULATOR
                          "${CMAKE_COMMAND};-E;env;${FERRO_SANITIZER_ENVIRONMENT}")
  endif()
  target_compile_definitions(ferro_${module}_tests PRIVATE
    FERRO_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    FERRO_BINARY="$<TARGET_FILE:ferro>"
    FERRO_TEST_TMPDIR="${CMAKE_BINARY_DIR}/test-tmp")
  gtest_discover_tests(ferro_${module}_tests DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "FERRO_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  add_dependencies(ferro_tests ferro_${module}_tests)
endfunction()

# Every test executable of the build's suites (and the program the CLI tests run), and nothing
# else (no benchmark, no fuzz target): what the sanitizer pass builds (scripts/sanitize.sh).
add_custom_target(ferro_tests)

ferro_test_suite(model ferro_model)
ferro_test_suite(control ferro_control)
ferro_test_suite(mpc ferro_mpc)
ferro_test_suite(tasks ferro_tasks)
# The camera registration's tests render their own chessboards (imgproc).
ferro_test_suite(estimation ferro_estimation opencv_imgproc)
ferro_test_suite(hardware ferro_hardware)
# The firmware's C, driven from GoogleTest; the host's protocol code is its counterpart.
ferro_test_suite(firmware ferro_firmware ferro_hardware)
add_test(NAME FirmwareUsesNoHeap
         COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DLIBRARY=$<TARGET_FILE:ferro_firmware>
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/firmware/no_heap_check.cmake)
# With clang at hand (scripts/setup.sh installs it for the fuzz targets), the firmware is also
# built for a Cortex-M4 and a 16-bit-int MSP430.
find_program(FERRO_CLANG clang)
if(FERRO_CLANG)
  add_test(NAME FirmwareBuildsForSmallParts
           COMMAND ${CMAKE_COMMAND} -DCLANG=${FERRO_CLANG} -DSOURCE=${PROJECT_SOURCE_DIR}/firmware
                   -DOUT=${CMAKE_CURRENT_BINARY_DIR}/firmware-cross -P ${CMAKE_CURRENT_SOURCE_DIR}/firmware/cross_compile_check.cmake)
endif()
# The simulated rig's tests also close the loop with the PID baseline.
ferro_test_suite(sim ferro_sim ferro_mpc)
ferro_test_suite(console ferro_console)
# The console's API tests talk to it with cpp-httplib's client.
if(TARGET ferro_console_tests)
  target_link_libraries(ferro_console_tests PRIVATE PkgConfig::HTTPLIB)
endif()

# The console in a real browser: Debian's chromium, headless, driven through the DevTools
# protocol (tests/browser/console_browser_test.py; scripts/setup.sh installs both). It runs a
# real-time simulation of about 30 s and leaves a screenshot in the build folder. Not under the
# sanitizers: there the simulation cannot keep real time.
if("app" IN_LIST FERRO_TEST_SUITES)
  # `ferro calibrate-camera`'s test writes its chessboard images as PNG files; the rig CLI's
  # console test talks to the console with cpp-httplib's client.
  ferro_test_suite(app ferro_cli opencv_imgcodecs)
  target_link_libraries(ferro_app_tests PRIVATE PkgConfig::HTTPLIB)
  # The command-line tests run the real program.
  add_dependencies(ferro_app_tests ferro)
  add_dependencies(ferro_tests ferro)
  # Another project builds against the installed package (find_package(Ferro), Ferro::model).
  add_test(NAME ConsumerProjectBuildsAgainstTheInstalledPackage
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/consumer/check.sh ${PROJECT_BINARY_DIR}
                   ${CMAKE_CURRENT_SOURCE_DIR}/consumer "${FERRO_SANITIZE}")
endif()
# A real single-node Slurm, started by the tests' own scripts (scripts/slurm/local_slurm.sh,
# docs/slurm.md): an array job, then a sweep through sbatch collected and checked against the
# local executor. Skipped (77, with the reason) only when Slurm cannot start here.
if("app" IN_LIST FERRO_TEST_SUITES AND NOT FERRO_SANITIZE)
  add_test(NAME LocalSlurmRunsAnArrayJob COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/local_slurm_smoke.sh)
  add_test(NAME SweepOnALocalSlurm
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/sweep_on_slurm.sh $<TARGET_FILE:ferro>
                   ${PROJECT_BINARY_DIR}/sweep-on-slurm)
  set_tests_properties(LocalSlurmRunsAnArrayJob SweepOnALocalSlurm PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300
                       RUN_SERIAL TRUE)
endif()
if("app" IN_LIST FERRO_TEST_SUITES AND NOT FERRO_SANITIZE)
  add_test(NAME ConsoleInARealBrowser
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/browser/console_browser_test.py $<TARGET_FILE:ferro>
                   ${PROJECT_SOURCE_DIR}/scenarios/console-transport.yaml ${PROJECT_BINARY_DIR}/console-browser)
  set_tests_properties(ConsoleInARealBrowser PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)
endif()

# A run must not depend on the compiler: no two random draws in one statement whose order C++
# leaves unspecified (scripts/check_draw_order.py), and the check catches the ones it should.
add_test(NAME RandomDrawsAreSequenced COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check_draw_order.py
                                              ${PROJECT_SOURCE_DIR})
add_test(NAME RandomDrawsAreRefusedUnsequenced
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check_draw_order.py --files
                 ${CMAKE_CURRENT_SOURCE_DIR}/support/unsequenced_draws.txt)
set_tests_properties(RandomDrawsAreRefusedUnsequenced PROPERTIES PASS_REGULAR_EXPRESSION
                     "unsequenced_draws.txt:3:.*unsequenced_draws.txt:4:.*unsequenced_draws.txt:5:")

# FERRO_TEST_SUITES names known suites only: a configure with a misspelt one stops, naming it.
add_test(NAME AnUnknownTestSuiteStopsTheConfigure
         COMMAND ${CMAKE_COMMAND} -S ${PROJECT_SOURCE_DIR} -B ${CMAKE_CURRENT_BINARY_DIR}/bad-suite-configure -G Ninja
                 -DFERRO_BUILD_BENCH=OFF -DFERRO_TEST_SUITES=model\\;modle)
set_tests_properties(AnUnknownTestSuiteStopsTheConfigure PROPERTIES
                     PASS_REGULAR_EXPRESSION "FERRO_TEST_SUITES: 'modle' is no test suite")

# The registration tests' synthetic chessboard views as PNG files, to try `ferro calibrate-camera`
# without a camera (docs/bring-up.md).
add_executable(ferro_chessboard_views tools/chessboard_views.cpp)
target_link_libraries(ferro_chessboard_views PRIVATE ferro_model opencv_imgproc opencv_imgcodecs fmt::fmt)
target_include_directories(ferro_chessboard_views PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
