# A controller of one's own as a C++ FMU on this project's model template (docs/adding-an-fmu.md),
# built beside the project from the checkout:
#   cmake -S examples/cpp_controller -B build/cpp_controller -G Ninja && cmake --build build/cpp_controller
# writes build/cpp_controller/fmus/PDControllerCpp.fmu (FMI 2.0) and fmus/fmi3/PDControllerCpp.fmu.
cmake_minimum_required(VERSION 3.20)
project(cpp_controller LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_CXX_VISIBILITY_PRESET hidden)
option(WRIGGLE_ZIG "cross-build the FMUs for other platforms with zig" OFF)
set(WRIGGLE_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. CACHE PATH "the wriggle checkout")
include(${WRIGGLE_ROOT}/cmake/WriggleDependencies.cmake)
include(${WRIGGLE_ROOT}/cmake/WriggleFmu.cmake)
wriggle_read_registry(${CMAKE_SOURCE_DIR}/fmus/registry.json)
foreach(folder ${WRIGGLE_FMU_FOLDERS})
  add_subdirectory(fmus/${folder})
endforeach()
