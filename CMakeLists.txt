cmake_minimum_required(VERSION 3.18)
project(ferro VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(FERRO_BUILD_TESTS "Build the GoogleTest suites" ON)
option(FERRO_BUILD_BENCH "Build the Google Benchmark suite" ON)

add_compile_options(-Wall -Wextra)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
find_package(OpenCV REQUIRED COMPONENTS core imgproc videoio)

# Every library keeps its sources in src/ and its public headers in include/ferro/<lib>/.
function(ferro_library name)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
  add_library(${name} STATIC ${sources})
  target_include_directories(${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
endfunction()

add_subdirectory(model)
add_subdirectory(mpc)
add_subdirectory(estimation)
add_subdirectory(hardware)
add_subdirectory(app)

if(FERRO_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

if(FERRO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
