# The firmware needs nothing from a C library but the mem* functions a compiler may call for a
# loop: no heap (malloc, free), no stdio, no maths library. Reads the undefined symbols of the
# static library with nm; symbols the library defines itself and the sanitizers' runtime (in an
# instrumented build) do not count. Usage: cmake -DNM=nm -DLIBRARY=libferro_firmware.a -P ...
execute_process(COMMAND ${NM} -u ${LIBRARY} OUTPUT_VARIABLE undefined RESULT_VARIABLE failed)
if(failed)
  message(FATAL_ERROR "${NM} -u ${LIBRARY} failed")
endif()
execute_process(COMMAND ${NM} --defined-only ${LIBRARY} OUTPUT_VARIABLE defined)
string(REGEX MATCHALL "[^ \n]+\n" lines "${undefined}")
set(foreign "")
foreach(line ${lines})
  string(STRIP "${line}" symbol)
  if(symbol MATCHES ":$" OR symbol STREQUAL "U" OR symbol STREQUAL "")
    continue()
  endif()
  if(symbol MATCHES "^(memcpy|memmove|memset|__stack_chk_fail|__stack_chk_guard)$" OR
     symbol MATCHES "^__(asan|ubsan|sanitizer|sancov|gcov)")
    continue()
  endif()
  if(defined MATCHES " ${symbol}\n")
    continue()
  endif()
  list(APPEND foreign ${symbol})
endforeach()
if(foreign)
  message(FATAL_ERROR "the firmware calls outside itself: ${foreign}")
endif()
message(STATUS "the firmware needs only itself and mem*")
