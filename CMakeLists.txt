# drycoat: C++17 coupling library, LIGGGHTS driver and tests.
cmake_minimum_required(VERSION 3.18)
project(drycoat VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
add_compile_options(-Wall -Wextra -Wpedantic)
# Link-time optimisation lets the per-particle calls of the drag fix (locator, drag law,
# interpolation: separate translation units) inline into one loop.
include(CheckIPOSupported)
check_ipo_supported(RESULT DRYCOAT_IPO OUTPUT _ipo_msg LANGUAGES CXX)
if(DRYCOAT_IPO AND CMAKE_BUILD_TYPE STREQUAL "Release")
  set(CMAKE_INTERPROCEDURAL_OPTIMIZATION ON)
endif()

find_package(MPI REQUIRED COMPONENTS CXX)
# VTK: Debian's 9.1 (libvtk9-dev), the one libliggghts links: the drag fix reads the case
# inside LIGGGHTS, and two VTKs in one process (ParaView's and Debian's) crash at exit.
find_package(VTK 9 REQUIRED COMPONENTS IOGeometry CommonCore CommonDataModel FiltersCore)
find_package(GTest REQUIRED)
find_library(LIGGGHTS_LIBRARY NAMES liggghts REQUIRED)

enable_testing()
add_subdirectory(coupling)
add_subdirectory(tests)
