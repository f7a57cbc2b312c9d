ferro_library(ferro_estimation)
target_link_libraries(ferro_estimation PUBLIC ferro_model opencv_core PRIVATE fmt::fmt)
