# The controllers' interface (Controller, Command) and the references they follow: what the rig
# loop needs of a controller, without the solvers behind it.
ferro_library(ferro_control)
target_link_libraries(ferro_control PUBLIC ferro_model PRIVATE fmt::fmt)
