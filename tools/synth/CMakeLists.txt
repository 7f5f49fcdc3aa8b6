# synth: synthetic office building recorded by a simulated Kinect.
add_executable(synth synth.cpp render.cpp building.cpp)
target_link_libraries(synth PRIVATE semloc_cli TBB::tbb)
target_compile_options(synth PRIVATE -Wall -Wextra)

add_dependencies(semloc_tools synth)

# synth-layout: a PCD dataset written in a public dataset's layout (TUM, SUN
# RGB-D, NYU's labelled .mat, ImageCLEF 2014), for the importers' end-to-end
# tests. 16-bit PNG with libpng (stb writes 8-bit only), .mat with libmatio.
find_package(PNG REQUIRED)
add_executable(synth-layout layout.cpp)
target_link_libraries(synth-layout PRIVATE semloc_core PNG::PNG PkgConfig::STB PkgConfig::MATIO)
target_compile_options(synth-layout PRIVATE -Wall -Wextra)
add_dependencies(semloc_tools synth-layout)
