# The composition of the parts (scenario files, the closed loop, logs and summaries) is a library
# so that tests and benchmarks drive exactly what `ferro` runs.
ferro_library(ferro_app)
target_link_libraries(ferro_app PUBLIC ferro_mpc ferro_hardware ferro_estimation ferro_model
                      nlohmann_json::nlohmann_json opencv_imgproc)

add_executable(ferro main.cpp)
target_link_libraries(ferro PRIVATE ferro_app CLI11::CLI11)
# `ferro study` draws its plots with the repository's matplotlib script (--plot-script overrides).
target_compile_definitions(ferro PRIVATE FERRO_PLOT_SCRIPT="${PROJECT_SOURCE_DIR}/scripts/plot_study.py")
