# bench-kmeans-run: the C++ side of tools/bench-kmeans. One k-means run on a
# float32 .npy sample, by semloc::kmeans or (when faiss is installed, Debian
# libfaiss-dev) by faiss::Clustering; writes the centroids as .npy for the
# script's one exact inertia. Without faiss it is built with --method semloc only.
add_executable(bench-kmeans-run bench_kmeans_run.cpp)
target_link_libraries(bench-kmeans-run PRIVATE semloc_core TBB::tbb CLI11::CLI11)
target_compile_options(bench-kmeans-run PRIVATE -Wall -Wextra)
add_dependencies(semloc_tools bench-kmeans-run)

find_library(SEMLOC_FAISS_LIBRARY NAMES faiss)
find_path(SEMLOC_FAISS_INCLUDE_DIR NAMES faiss/Clustering.h)
find_package(OpenMP QUIET COMPONENTS CXX)
find_package(BLAS QUIET)
find_package(LAPACK QUIET)
if(SEMLOC_FAISS_LIBRARY AND SEMLOC_FAISS_INCLUDE_DIR AND OpenMP_CXX_FOUND AND BLAS_FOUND AND LAPACK_FOUND)
  message(STATUS "bench-kmeans-run: with faiss ${SEMLOC_FAISS_LIBRARY}")
  target_compile_definitions(bench-kmeans-run PRIVATE SEMLOC_WITH_FAISS=1)
  target_include_directories(bench-kmeans-run SYSTEM PRIVATE ${SEMLOC_FAISS_INCLUDE_DIR})
  target_link_libraries(bench-kmeans-run PRIVATE ${SEMLOC_FAISS_LIBRARY} OpenMP::OpenMP_CXX ${LAPACK_LIBRARIES}
                        ${BLAS_LIBRARIES})
else()
  message(STATUS "bench-kmeans-run: faiss (faiss/Clustering.h, libfaiss, OpenMP, BLAS, LAPACK) not found: --method semloc only")
endif()
