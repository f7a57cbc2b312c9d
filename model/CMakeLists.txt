# The built-in `paper` rig is the same file users read: config/rig-paper.yaml, embedded at build time.
set(FERRO_PAPER_RIG_FILE ${PROJECT_SOURCE_DIR}/config/rig-paper.yaml)
set(FERRO_GENERATED_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_custom_command(
  OUTPUT ${FERRO_GENERATED_DIR}/ferro/model/builtin_rigs.inc
  COMMAND ${CMAKE_COMMAND} -DINPUT=${FERRO_PAPER_RIG_FILE}
          -DOUTPUT=${FERRO_GENERATED_DIR}/ferro/model/builtin_rigs.inc
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
  DEPENDS ${FERRO_PAPER_RIG_FILE} ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
  COMMENT "Embedding config/rig-paper.yaml")

ferro_library(ferro_model)
target_sources(ferro_model PRIVATE ${FERRO_GENERATED_DIR}/ferro/model/builtin_rigs.inc)
target_include_directories(ferro_model PRIVATE ${FERRO_GENERATED_DIR})
target_link_libraries(ferro_model PUBLIC Eigen3::Eigen yaml-cpp PRIVATE fmt::fmt)

# SuiteSparse (CHOLMOD) solves the field calibration's sparse normal equations. Debian 12's
# libsuitesparse-dev ships no CMake package, so headers and libraries are found directly.
find_path(SUITESPARSE_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
foreach(lib cholmod amd camd colamd ccolamd suitesparseconfig)
  find_library(SUITESPARSE_${lib}_LIBRARY ${lib} REQUIRED)
  list(APPEND SUITESPARSE_LIBRARIES ${SUITESPARSE_${lib}_LIBRARY})
endforeach()
target_include_directories(ferro_model PRIVATE ${SUITESPARSE_INCLUDE_DIR})
target_link_libraries(ferro_model PRIVATE ${SUITESPARSE_LIBRARIES})
