ferro_library(ferro_hardware)
find_package(Threads REQUIRED)
target_link_libraries(ferro_hardware PUBLIC ferro_model ferro_mpc ferro_estimation opencv_core opencv_videoio
                      Threads::Threads)
