# semloc-import: a labelled RGB-D dataset in its own layout -> a manifest
# (subcommands pcd, imageclef, nyu, sun, tum); semloc-manifest is its `pcd`
# subcommand under the name it had before (the same source).
add_executable(semloc-import main.cpp)
target_link_libraries(semloc-import PRIVATE semloc_cli)
target_compile_options(semloc-import PRIVATE -Wall -Wextra)
add_executable(semloc-manifest main.cpp)
target_compile_definitions(semloc-manifest PRIVATE SEMLOC_MANIFEST_ALIAS=1)
target_link_libraries(semloc-manifest PRIVATE semloc_cli)
target_compile_options(semloc-manifest PRIVATE -Wall -Wextra)
add_dependencies(semloc_tools semloc-import semloc-manifest)
