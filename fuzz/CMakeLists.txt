# One libFuzzer target per parser (issue 18; docs/inputs.md). Only configured with
# -DFERRO_FUZZ=ON and clang, by scripts/fuzz.sh in build-fuzz: the whole of ferro_model (the
# YAML reader, rigs, field maps), the firmware and the parsers' own sources are built with
# coverage, AddressSanitizer and UndefinedBehaviorSanitizer; the rest of Ferro is not built.

set(FERRO_FUZZ_SOURCES_DIR ${PROJECT_SOURCE_DIR})
set(FERRO_FUZZ_INCLUDES
    ${PROJECT_SOURCE_DIR}/app/include ${PROJECT_SOURCE_DIR}/control/include ${PROJECT_SOURCE_DIR}/mpc/include
    ${PROJECT_SOURCE_DIR}/hardware/include ${PROJECT_SOURCE_DIR}/sim/include ${PROJECT_SOURCE_DIR}/estimation/include
    ${PROJECT_SOURCE_DIR}/tasks/include)

function(ferro_fuzzer name)
  add_executable(${name} ${ARGN})
  target_include_directories(${name} PRIVATE ${FERRO_FUZZ_INCLUDES} ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ferro_model fmt::fmt)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

# A scenario's content hash (app/src/sha256.cpp) is OpenSSL's; its plant profile sets the
# simulated camera's settings (sim/src/paper_camera_settings.cpp), whose header is OpenCV's
# (the system's library, not instrumented: only its core types are used).
find_package(OpenSSL REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core)
ferro_fuzzer(scenario_fuzz scenario_fuzz.cpp ${PROJECT_SOURCE_DIR}/app/src/scenario.cpp
             ${PROJECT_SOURCE_DIR}/app/src/sha256.cpp ${PROJECT_SOURCE_DIR}/app/src/plant_profile.cpp
             ${PROJECT_SOURCE_DIR}/sim/src/paper_camera_settings.cpp ${PROJECT_SOURCE_DIR}/control/src/reference.cpp
             ${PROJECT_SOURCE_DIR}/control/src/operator_paths.cpp
             ${PROJECT_SOURCE_DIR}/tasks/src/task_spec.cpp ${PROJECT_SOURCE_DIR}/tasks/src/task_goals.cpp)
target_include_directories(scenario_fuzz PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(scenario_fuzz PRIVATE OpenSSL::Crypto opencv_core)
ferro_fuzzer(rig_fuzz rig_fuzz.cpp)
ferro_fuzzer(settings_fuzz settings_fuzz.cpp ${PROJECT_SOURCE_DIR}/app/src/controller_settings.cpp
             ${PROJECT_SOURCE_DIR}/app/src/ipopt_options.cpp)
target_link_libraries(settings_fuzz PRIVATE PkgConfig::IPOPT)
ferro_fuzzer(measurement_csv_fuzz measurement_csv_fuzz.cpp ${PROJECT_SOURCE_DIR}/app/src/measurement_csv.cpp
             ${PROJECT_SOURCE_DIR}/app/src/csv.cpp)
ferro_fuzzer(field_file_fuzz field_file_fuzz.cpp)
ferro_fuzzer(motion_log_fuzz motion_log_fuzz.cpp ${PROJECT_SOURCE_DIR}/app/src/motion_log.cpp ${PROJECT_SOURCE_DIR}/app/src/csv.cpp)
ferro_fuzzer(coil_frame_fuzz coil_frame_fuzz.cpp ${PROJECT_SOURCE_DIR}/hardware/src/coil_protocol.cpp)
# The firmware's side of the same frames, in C against the firmware alone (built with coverage
# and the sanitizers like everything in this configuration).
add_executable(firmware_frame_fuzz firmware_frame_fuzz.c)
set_target_properties(firmware_frame_fuzz PROPERTIES C_STANDARD 99 C_EXTENSIONS OFF)
target_link_libraries(firmware_frame_fuzz PRIVATE ferro_firmware)
target_link_options(firmware_frame_fuzz PRIVATE -fsanitize=fuzzer)

add_custom_target(ferro_fuzzers DEPENDS scenario_fuzz rig_fuzz settings_fuzz measurement_csv_fuzz field_file_fuzz
                                        coil_frame_fuzz firmware_frame_fuzz motion_log_fuzz)
