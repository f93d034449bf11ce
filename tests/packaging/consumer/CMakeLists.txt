# A tiny project that uses an installed vfix, as a user would (tests/packaging/packaging.cmake).
cmake_minimum_required(VERSION 3.25)
project(vfix_consumer LANGUAGES CXX)
find_package(vfix 0.1 REQUIRED)
add_executable(vfix_consumer main.cpp)
target_link_libraries(vfix_consumer PRIVATE vfix::vfix)
