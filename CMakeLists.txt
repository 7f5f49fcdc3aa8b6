cmake_minimum_required(VERSION 3.20)
# C is required: Debian's VTK config (pulled in by PCL) declares an MPI C target.
project(semloc VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SEMLOC_BUILD_TESTS "Build the GoogleTest suite" ON)

# PCL brings Eigen and the compile flags (SSE etc.) it was built with; we add none.
find_package(PCL 1.13 REQUIRED COMPONENTS common io search kdtree features keypoints filters)
find_package(HDF5 REQUIRED COMPONENTS C CXX)
find_package(ZLIB REQUIRED)  # the deflate filter of our chunks, applied in parallel (core/io/src/h5_filters.cpp)
find_package(nlohmann_json 3 REQUIRED)
find_package(TBB REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)
# images of RGB-D datasets (PNG 8/16-bit, JPEG, PGM/PPM): Debian libstb-dev
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
# JPEG colour images as libjpeg-based readers decode them: Debian libturbojpeg0-dev
pkg_check_modules(TURBOJPEG REQUIRED IMPORTED_TARGET libturbojpeg)
# MATLAB .mat files (v5, and v7.3 = HDF5) of the dataset importers: Debian libmatio-dev
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)
# show's frame pictures: drawn and written as PNG by Cairo (Debian libcairo2-dev; text in DejaVu Sans)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
find_library(LIBSVM_LIBRARY NAMES svm REQUIRED)
find_path(LIBSVM_INCLUDE_DIR NAMES svm.h PATH_SUFFIXES libsvm REQUIRED)
# the linear classifier (core/plugins/src/linear.cpp): Debian liblinear-dev
find_library(LIBLINEAR_LIBRARY NAMES linear REQUIRED)
find_path(LIBLINEAR_INCLUDE_DIR NAMES linear.h REQUIRED)

set(SEMLOC_BIN_DIR ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${SEMLOC_BIN_DIR})
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

add_subdirectory(core)
add_subdirectory(stages)
add_subdirectory(tools)

if(SEMLOC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
