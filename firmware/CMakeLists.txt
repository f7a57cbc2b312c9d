# The reference firmware of the coil driver's DSP (docs/firmware.md): portable C99, no heap,
# built with the strictest warnings as errors. `ferro dsp-emulator` runs exactly this code.
add_library(ferro_firmware STATIC src/crc16.c src/frame_parser.c src/reply_frame.c src/device.c)
target_include_directories(ferro_firmware PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                 $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
set_target_properties(ferro_firmware PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF
                                                EXPORT_NAME firmware)
# -Wconversion: a 16-bit int (TI C28x, MSP430) must not change what an expression means.
target_compile_options(ferro_firmware PRIVATE -Wall -Wextra -pedantic -Werror -Wconversion -Wsign-conversion)
add_library(Ferro::firmware ALIAS ferro_firmware)
install(TARGETS ferro_firmware EXPORT FerroTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
