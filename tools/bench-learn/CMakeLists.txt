# bench-learn: our k-means and word assignment (semloc_core) against faiss's
# exact flat index, on real descriptors. Built only when faiss is installed
# (Debian: libfaiss-dev); without it the rest of the build is unaffected.
find_library(SEMLOC_FAISS_LIBRARY NAMES faiss)
find_path(SEMLOC_FAISS_INCLUDE_DIR NAMES faiss/IndexFlat.h)
if(NOT SEMLOC_FAISS_LIBRARY OR NOT SEMLOC_FAISS_INCLUDE_DIR)
  message(STATUS "bench-learn: faiss not found (faiss/IndexFlat.h, libfaiss): not built")
  return()
endif()
# faiss (a static library in Debian) needs OpenMP and a BLAS/LAPACK
find_package(OpenMP QUIET COMPONENTS CXX)
find_package(BLAS QUIET)
find_package(LAPACK QUIET)
if(NOT OpenMP_CXX_FOUND OR NOT BLAS_FOUND OR NOT LAPACK_FOUND)
  message(STATUS "bench-learn: faiss found but OpenMP, BLAS or LAPACK missing: not built")
  return()
endif()
message(STATUS "bench-learn: faiss ${SEMLOC_FAISS_LIBRARY}")

add_executable(bench-learn bench_learn.cpp)
target_include_directories(bench-learn SYSTEM PRIVATE ${SEMLOC_FAISS_INCLUDE_DIR})
target_link_libraries(bench-learn PRIVATE semloc_core TBB::tbb CLI11::CLI11 ${SEMLOC_FAISS_LIBRARY}
                      OpenMP::OpenMP_CXX ${LAPACK_LIBRARIES} ${BLAS_LIBRARIES})
target_compile_options(bench-learn PRIVATE -Wall -Wextra)
add_dependencies(semloc_tools bench-learn)
