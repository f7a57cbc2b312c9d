# The operator console: the live view (Overlay), the loop's handoff of snapshots and tasks, and
# the HTTP server (cpp-httplib) with the page compiled in.
set(FERRO_CONSOLE_GENERATED ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(web_sources)
foreach(asset index.html console.js console.css)
  set(output ${FERRO_CONSOLE_GENERATED}/ferro/console/web/${asset}.inc)
  add_custom_command(
    OUTPUT ${output}
    COMMAND ${CMAKE_COMMAND} -DINPUT=${CMAKE_CURRENT_SOURCE_DIR}/web/${asset} -DOUTPUT=${output}
            -P ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/web/${asset} ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
    COMMENT "Embedding the console's ${asset}")
  list(APPEND web_sources ${output})
endforeach()

find_package(Threads REQUIRED)
ferro_library(ferro_console)
target_sources(ferro_console PRIVATE ${web_sources})
target_include_directories(ferro_console PRIVATE ${FERRO_CONSOLE_GENERATED})
target_link_libraries(ferro_console PUBLIC ferro_hardware ferro_control ferro_estimation ferro_model
                      nlohmann_json::nlohmann_json opencv_core opencv_imgproc
                      PRIVATE PkgConfig::HTTPLIB opencv_imgcodecs Threads::Threads fmt::fmt)
