# Writes OUTPUT: the source tree's `git describe` (or FALLBACK outside git) as a C++ string
# literal, rewriting the file only when it changes so that an unchanged version rebuilds nothing.
execute_process(COMMAND git -C ${SOURCE_DIR} describe --always --dirty --tags
                OUTPUT_VARIABLE version OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE failed)
if(failed OR version STREQUAL "")
  set(version ${FALLBACK})
endif()
set(text "\"${version}\"\n")
if(EXISTS ${OUTPUT})
  file(READ ${OUTPUT} old)
endif()
if(NOT old STREQUAL text)
  file(WRITE ${OUTPUT} "${text}")
endif()
