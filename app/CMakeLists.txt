# The composition of the parts (scenario files, the closed loop, logs and summaries) is a library
# so that tests and benchmarks drive exactly what `ferro` runs.
set(FERRO_APP_GENERATED ${CMAKE_CURRENT_BINARY_DIR}/generated)
# `ferro --version` and summary.json's provenance: git describe at build time, every build.
add_custom_target(ferro_version_inc
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DFALLBACK=${PROJECT_VERSION}
          -DOUTPUT=${FERRO_APP_GENERATED}/ferro/app/version.inc -P ${PROJECT_SOURCE_DIR}/cmake/version.cmake
  BYPRODUCTS ${FERRO_APP_GENERATED}/ferro/app/version.inc
  COMMENT "Reading the version from git")
# The built-in controller defaults' text, for summary.json's settings_sha256.
add_custom_command(
  OUTPUT ${FERRO_APP_GENERATED}/ferro/app/default_controllers.inc
  COMMAND ${CMAKE_COMMAND} -DINPUT=${PROJECT_SOURCE_DIR}/config/controllers.yaml
          -DOUTPUT=${FERRO_APP_GENERATED}/ferro/app/default_controllers.inc
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
  DEPENDS ${PROJECT_SOURCE_DIR}/config/controllers.yaml ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
  COMMENT "Embedding config/controllers.yaml")

find_package(OpenSSL REQUIRED)
ferro_library(ferro_app)
target_sources(ferro_app PRIVATE ${FERRO_APP_GENERATED}/ferro/app/default_controllers.inc)
add_dependencies(ferro_app ferro_version_inc)
target_include_directories(ferro_app PRIVATE ${FERRO_APP_GENERATED})
target_link_libraries(ferro_app PUBLIC ferro_tasks ferro_mpc ferro_console ferro_sim ferro_hardware ferro_control ferro_estimation ferro_model
                      nlohmann_json::nlohmann_json opencv_imgproc PRIVATE OpenSSL::Crypto fmt::fmt opencv_imgcodecs)

# The command line (cli/): one registration function per sub-command, the shared option
# helpers and the exit-code policy. A library of its own, so that tests drive the policy; it is
# the program's, not part of the installed package.
file(GLOB FERRO_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_library(ferro_cli STATIC ${FERRO_CLI_SOURCES})
target_include_directories(ferro_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ferro_cli PUBLIC ferro_app CLI11::CLI11 PRIVATE fmt::fmt)
# `ferro study` draws its plots with the repository's matplotlib script (--plot-script overrides).
target_compile_definitions(ferro_cli PRIVATE FERRO_PLOT_SCRIPT="${PROJECT_SOURCE_DIR}/scripts/plot_study.py")

add_executable(ferro main.cpp)
target_link_libraries(ferro PRIVATE ferro_cli)
install(TARGETS ferro RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
