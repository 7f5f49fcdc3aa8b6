add_executable(semloc-clouds semloc_clouds.cpp)
target_link_libraries(semloc-clouds PRIVATE semloc_cli)
add_dependencies(semloc_tools semloc-clouds)
