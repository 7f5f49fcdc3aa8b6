# bench-frames: read + cloud per frame, image pair against its PCD copy.
add_executable(bench-frames bench_frames.cpp)
target_link_libraries(bench-frames PRIVATE semloc_core CLI11::CLI11)
target_compile_definitions(bench-frames PRIVATE SEMLOC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_options(bench-frames PRIVATE -Wall -Wextra)
add_dependencies(semloc_tools bench-frames)
