# A project of someone else's, built against an installed Ferro (tests/consumer/check.sh).
cmake_minimum_required(VERSION 3.18)
project(ferro_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(Ferro REQUIRED)
add_executable(ferro_consumer main.cpp)
target_link_libraries(ferro_consumer PRIVATE Ferro::model)
