# synth: synthetic office building recorded by a simulated Kinect.
add_executable(synth synth.cpp render.cpp building.cpp)
target_link_libraries(synth PRIVATE semloc_cli TBB::tbb)
target_compile_options(synth PRIVATE -Wall -Wextra)

# semloc-manifest: a manifest from a folder of PCD files and a CSV of labels.
add_executable(semloc-manifest manifest_main.cpp)
target_link_libraries(semloc-manifest PRIVATE semloc_cli)
target_compile_options(semloc-manifest PRIVATE -Wall -Wextra)

add_dependencies(semloc_tools synth semloc-manifest)
