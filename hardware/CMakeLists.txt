ferro_library(ferro_hardware)
find_package(Threads REQUIRED)
target_link_libraries(ferro_hardware PUBLIC ferro_control ferro_estimation ferro_model opencv_core opencv_videoio
                      Threads::Threads PRIVATE fmt::fmt)
