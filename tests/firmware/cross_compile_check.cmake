# The firmware compiled for two small parts with clang's cross targets: a Cortex-M4
# (thumbv7em, 32-bit int) and an MSP430 (16-bit int, as on a TI C28x), freestanding, with the
# firmware's own flags and -Werror: whatever builds here without a warning builds for a
# microcontroller. Usage: cmake -DCLANG=clang -DSOURCE=<firmware dir> -DOUT=<dir> -P ...
file(GLOB sources ${SOURCE}/src/*.c)
file(MAKE_DIRECTORY ${OUT})
foreach(target thumbv7em-none-eabi msp430-none-elf)
  foreach(source ${sources})
    get_filename_component(name ${source} NAME_WE)
    execute_process(COMMAND ${CLANG} --target=${target} -ffreestanding -std=c99 -Wall -Wextra -pedantic -Werror
                            -Wconversion -Wsign-conversion -Os -I${SOURCE}/include -c ${source}
                            -o ${OUT}/${target}-${name}.o
                    RESULT_VARIABLE failed OUTPUT_VARIABLE out ERROR_VARIABLE out)
    if(failed)
      message(FATAL_ERROR "${source} does not build for ${target}:\n${out}")
    endif()
  endforeach()
endforeach()
message(STATUS "the firmware builds for thumbv7em-none-eabi and msp430-none-elf")
