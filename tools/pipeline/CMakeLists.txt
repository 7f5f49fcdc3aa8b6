add_executable(semloc-clouds semloc_clouds.cpp)
target_link_libraries(semloc-clouds PRIVATE semloc_cli)
add_dependencies(semloc_tools semloc-clouds)
add_executable(semloc-cloud semloc_cloud.cpp)
target_link_libraries(semloc-cloud PRIVATE semloc_cli)
add_dependencies(semloc_tools semloc-cloud)
# semloc-pipeline: the pipeline's declaration as Makefile.pipeline's fragment
# ($(BUILD)/pipeline.mk, written after every link so that a new plug-in or
# stage reaches Make) and as lists for the tools.
add_executable(semloc-pipeline semloc_pipeline.cpp)
target_link_libraries(semloc-pipeline PRIVATE semloc_cli)
add_dependencies(semloc_tools semloc-pipeline)
add_custom_command(TARGET semloc-pipeline POST_BUILD
  COMMAND semloc-pipeline mk --out ${CMAKE_BINARY_DIR}/pipeline.mk
  COMMENT "semloc-pipeline: writing ${CMAKE_BINARY_DIR}/pipeline.mk")
