# The benchmark's baseline (tools/benchmark): what a user would write with PCL
# alone, and the comparison of its descriptors with semloc's.
#   pcl-baseline   load, normals, uniform sampling, FPFH/PFH/PFHRGB; plain PCL,
#                  single-threaded, no semloc code
#   bench-compare  semloc's keypoints + descriptors against pcl-baseline's output
#   bench-frame    one frame in one process (read, normals, feature) at 1 and 2 threads
#   bench-normals  radius normals: semloc's own against PCL's, CPU per core, 1 and 2 threads
add_executable(pcl-baseline pcl_baseline.cpp)
target_link_libraries(pcl-baseline PRIVATE semloc_pcl)
target_compile_options(pcl-baseline PRIVATE -Wall -Wextra)

add_executable(bench-compare compare.cpp)
target_link_libraries(bench-compare PRIVATE semloc_cli)
target_compile_options(bench-compare PRIVATE -Wall -Wextra)

add_executable(bench-frame frame.cpp)
target_link_libraries(bench-frame PRIVATE semloc_core TBB::tbb)
target_compile_options(bench-frame PRIVATE -Wall -Wextra)

add_executable(bench-normals normals.cpp)
target_link_libraries(bench-normals PRIVATE semloc_core TBB::tbb)
target_compile_options(bench-normals PRIVATE -Wall -Wextra)

add_dependencies(semloc_tools pcl-baseline bench-compare bench-frame bench-normals)

# bench-shot: one frame's SHOT / Color-SHOT, PCL's estimator against semloc's
# own in one process (the feature alone), 1 and 2 threads (tools/benchmark part 5)
add_executable(bench-shot ${CMAKE_CURRENT_SOURCE_DIR}/../bench-shot/shot_bench.cpp)
target_link_libraries(bench-shot PRIVATE semloc_core TBB::tbb)
target_compile_options(bench-shot PRIVATE -Wall -Wextra)
add_dependencies(semloc_tools bench-shot)
