# The simulated rig: the plant behind a rendered camera, a simulated coil driver, and the DSP
# emulator on a pseudo-terminal (the reference firmware on an emulated board). It implements
# hardware's device interfaces.
ferro_library(ferro_sim)
target_link_libraries(ferro_sim PUBLIC ferro_hardware ferro_estimation ferro_model ferro_firmware PRIVATE fmt::fmt)
