cmake_minimum_required(VERSION 3.16)
project(superquadric_grasp VERSION 0.1.0 LANGUAGES C CXX)

# The superquadric grasping toolkit: one core library (namespace sq), thin command-line tools on
# top of it, tests and benchmarks. Every dependency is a Debian 12 package (scripts/setup.sh).

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SQ_BUILD_TESTS "Build the unit and end-to-end tests" ON)
option(SQ_BUILD_BENCHMARKS "Build the benchmarks" ON)
option(SQ_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SQ_FUZZ "Build the libFuzzer targets in fuzz/ (clang only; implies ASan + UBSan)" OFF)

if(SQ_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(SQ_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SQ_FUZZ needs clang: CC=clang CXX=clang++ cmake -DSQ_FUZZ=ON ...")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

include(GNUInstallDirs)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
# Debian's VTK (pulled in by PCL's config) refers to MPI::MPI_C without finding it itself.
find_package(MPI COMPONENTS C QUIET)
# PCL without its io module: cloud files are read and written by lib/io/src/{pcd,ply}_reader.cpp and cloud_writers.cpp
# (pcl_io links VTK, which would triple every tool's start-up time).
find_package(PCL 1.10 REQUIRED COMPONENTS common kdtree search sample_consensus)
find_package(liblzf REQUIRED)
find_package(Ceres REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc calib3d)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)  # image files (sq/io/image_io.h)
# FLANN's kd-tree, compiled into the filter module with PCL's templates, compresses with LZ4.
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
# MuJoCo (Debian libmujoco-dev) is optional: without it lib/sim, sq-eval-sim and their tests are
# skipped and `sq-eval simulate` reports that the simulator is not built.
find_package(mujoco QUIET)
if(mujoco_FOUND)
  set(SQ_HAVE_MUJOCO ON)
else()
  set(SQ_HAVE_MUJOCO OFF)
  message(STATUS "MuJoCo not found: lib/sim, sq-eval-sim and the simulation tests are skipped")
endif()

add_subdirectory(lib)
add_subdirectory(tools)

if(SQ_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SQ_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(SQ_FUZZ)
  add_subdirectory(fuzz)
endif()

install(DIRECTORY robot/ DESTINATION ${CMAKE_INSTALL_DATADIR}/sq/robot)
