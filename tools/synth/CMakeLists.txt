# synth: synthetic office building recorded by a simulated Kinect.
add_executable(synth synth.cpp render.cpp building.cpp)
target_link_libraries(synth PRIVATE semloc_cli TBB::tbb)
target_compile_options(synth PRIVATE -Wall -Wextra)

add_dependencies(semloc_tools synth)
