# Micro-benchmarks (design §9): every bench/micro/*.cpp goes into one executable.
file(GLOB micro_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/micro/*.cpp)
add_executable(ferro_bench_micro ${micro_sources})
target_link_libraries(ferro_bench_micro PRIVATE ferro_app ferro_tasks ferro_hardware ferro_estimation ferro_mpc ferro_model
                      benchmark::benchmark benchmark::benchmark_main)
# loop_bench.cpp times every controller on every scenarios/paper-*.yaml.
target_compile_definitions(ferro_bench_micro PRIVATE FERRO_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
