cmake_minimum_required(VERSION 3.18)
# C for the reference firmware of the coil driver's DSP (firmware/).
project(ferro VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(FERRO_BUILD_TESTS "Build the GoogleTest suites" ON)
option(FERRO_BUILD_BENCH "Build the Google Benchmark suite" ON)

# Every build warns (third-party headers are system includes and stay quiet); the tree builds
# without a warning. FERRO_WERROR makes a warning fail the build: CI's scripts/test.sh sets it,
# scripts/build.sh does not (a newer compiler's new warning should not stop a user's build).
add_compile_options(-Wall -Wextra -Wshadow -Wpedantic)
option(FERRO_WERROR "Treat every compiler warning as an error (-Werror)" OFF)
if(FERRO_WERROR)
  add_compile_options(-Werror)
endif()

# Sanitizers for the whole build, e.g. -DFERRO_SANITIZE=address,undefined (scripts/test.sh's
# second pass, in build-asan). Undefined behaviour stops the program, as a crash would.
set(FERRO_SANITIZE "" CACHE STRING "Comma-separated -fsanitize= list for every target; empty for none")
if(FERRO_SANITIZE)
  add_compile_options(-fsanitize=${FERRO_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer)
  # GCC 12's sanitizer instrumentation makes -Wmaybe-uninitialized fire inside libstdc++'s
  # <regex> and <functional> (a known GCC 12 false positive); the normal build keeps it.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_compile_options(-Wno-maybe-uninitialized)
  endif()
  add_link_options(-fsanitize=${FERRO_SANITIZE})
endif()

# Fuzz targets (fuzz/, scripts/fuzz.sh): clang's libFuzzer with ASan and UBSan on the parsers
# and ferro_model; nothing else is built in that configuration.
option(FERRO_FUZZ "Build only the parsers' libFuzzer targets (clang)" OFF)
if(FERRO_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang" OR NOT CMAKE_C_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "FERRO_FUZZ needs clang (-DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++): libFuzzer is clang's")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
# {fmt}: the one way text is made from values (docs/architecture.md, "Text").
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
# The operator console's HTTP server (Debian's libcpp-httplib-dev).
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
if(NOT FERRO_FUZZ)
  find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio calib3d)
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(FERRO_CMAKE_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/Ferro)

# Every library keeps its sources in src/ and its public headers in include/ferro/<lib>/. It is
# installed with its headers and exported as Ferro::<lib> (ferro_model -> Ferro::model), the
# name other projects link after find_package(Ferro); inside the tree the same alias works.
function(ferro_library name)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
  add_library(${name} STATIC ${sources})
  target_include_directories(${name} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                            $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  string(REPLACE "ferro_" "" short ${name})
  set_target_properties(${name} PROPERTIES EXPORT_NAME ${short})
  add_library(Ferro::${short} ALIAS ${name})
  install(TARGETS ${name} EXPORT FerroTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()

add_subdirectory(model)
add_subdirectory(firmware)
if(FERRO_FUZZ)
  add_subdirectory(fuzz)
  return()
endif()
add_subdirectory(control)
add_subdirectory(mpc)
add_subdirectory(tasks)
add_subdirectory(estimation)
add_subdirectory(hardware)
add_subdirectory(sim)
add_subdirectory(console)
add_subdirectory(app)

# The package: `cmake --install build --prefix P` gives P/bin/ferro, the libraries and their
# headers, the built-in configs in P/share/ferro/config, and P/lib/cmake/Ferro for
# find_package(Ferro) (tests/consumer builds a project against it).
install(FILES config/rig-paper.yaml config/controllers.yaml DESTINATION ${CMAKE_INSTALL_DATADIR}/ferro/config)
install(EXPORT FerroTargets NAMESPACE Ferro:: DESTINATION ${FERRO_CMAKE_INSTALL_DIR})
configure_package_config_file(cmake/FerroConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/FerroConfig.cmake
                              INSTALL_DESTINATION ${FERRO_CMAKE_INSTALL_DIR} PATH_VARS CMAKE_INSTALL_DATADIR)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/FerroConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/FerroConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/FerroConfigVersion.cmake
        DESTINATION ${FERRO_CMAKE_INSTALL_DIR})

if(FERRO_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

if(FERRO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
