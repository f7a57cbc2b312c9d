ferro_library(ferro_estimation)
# calib3d registers the camera from pattern images (camera_calibration.cpp); the tracker needs core only.
target_link_libraries(ferro_estimation PUBLIC ferro_model opencv_core PRIVATE fmt::fmt opencv_imgproc opencv_calib3d)
