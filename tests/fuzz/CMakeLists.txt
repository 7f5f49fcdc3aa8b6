# The libFuzzer targets, as a project of their own (tools/fuzz configures it):
#
#   cmake -S tests/fuzz -B /work/build-fuzz -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14
#   cmake --build /work/build-fuzz -j2
#
# It compiles, with -fsanitize=fuzzer-no-link,address,undefined, only the core
# sources the readers need (base, io, learn and the svm/knn classifier
# plug-ins that readModel makes), not the whole core: a few minutes on 2 cores.
# The regular build does not include this folder; its replay test
# (replay_test.cpp, a *_test.cpp like any other) runs the same target sources
# over corpus/ with gcc.
cmake_minimum_required(VERSION 3.20)
project(semloc_fuzz LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "the fuzz targets need clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++-14")
endif()

get_filename_component(SEMLOC_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
find_package(PCL 1.13 REQUIRED COMPONENTS common io)
find_package(HDF5 REQUIRED COMPONENTS C CXX)
find_package(ZLIB REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(TBB REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)
pkg_check_modules(TURBOJPEG REQUIRED IMPORTED_TARGET libturbojpeg)  # JPEG (system build, not instrumented)
find_library(LIBSVM_LIBRARY NAMES svm REQUIRED)
find_path(LIBSVM_INCLUDE_DIR NAMES svm.h PATH_SUFFIXES libsvm REQUIRED)

set(SAN -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
file(GLOB CORE_SRCS
  ${SEMLOC_ROOT}/core/base/src/*.cpp ${SEMLOC_ROOT}/core/io/src/*.cpp ${SEMLOC_ROOT}/core/learn/src/*.cpp)
list(APPEND CORE_SRCS ${SEMLOC_ROOT}/core/plugins/src/svm.cpp ${SEMLOC_ROOT}/core/plugins/src/knn.cpp
  ${SEMLOC_ROOT}/core/version.cpp)
# stb_image (Debian libstb-dev's header, the code libstb.so is built from)
# compiled here with ASan and the fuzzer's coverage, so that the image target
# sees inside the decoder; not UBSan: stb's own undefined shifts are not ours.
# libmatio and HDF5 are the system's (not instrumented).
add_library(fuzzstb OBJECT stb_image_impl.c)
target_include_directories(fuzzstb SYSTEM PRIVATE ${STB_INCLUDE_DIRS})
target_compile_options(fuzzstb PRIVATE -fsanitize=fuzzer-no-link,address -fno-omit-frame-pointer)
add_library(fuzzcore OBJECT ${CORE_SRCS})
target_include_directories(fuzzcore PUBLIC
  ${SEMLOC_ROOT}/core/base/include ${SEMLOC_ROOT}/core/io/include ${SEMLOC_ROOT}/core/learn/include)
target_include_directories(fuzzcore SYSTEM PUBLIC ${PCL_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS} ${LIBSVM_INCLUDE_DIR}
  ${STB_INCLUDE_DIRS} ${MATIO_INCLUDE_DIRS} ${TURBOJPEG_INCLUDE_DIRS})
target_compile_definitions(fuzzcore PUBLIC ${PCL_DEFINITIONS} ${HDF5_DEFINITIONS} SEMLOC_VERSION="fuzz")
target_compile_options(fuzzcore PUBLIC -fsanitize=fuzzer-no-link ${SAN})
target_link_libraries(fuzzcore PUBLIC ${PCL_LIBRARIES} ${HDF5_CXX_LIBRARIES} ${HDF5_LIBRARIES} ZLIB::ZLIB
  nlohmann_json::nlohmann_json TBB::tbb PkgConfig::XXHASH ${LIBSVM_LIBRARY} ${MATIO_LINK_LIBRARIES} ${TURBOJPEG_LINK_LIBRARIES})

foreach(t pcd manifest csv h5 matrix image tum sun spec mat)
  add_executable(fuzz_${t} fuzz_${t}.cpp)
  target_link_libraries(fuzz_${t} PRIVATE fuzzcore fuzzstb)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer ${SAN})
  target_compile_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
endforeach()
