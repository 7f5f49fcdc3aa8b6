# One thin main per executable: parse options, echo them, call core, report.
# A stage is one file here: its executable is built from it, and the pipeline's
# declaration (core/pipeline/src/declared.cpp) names it (a test checks both
# lists agree).
file(GLOB SEMLOC_STAGE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_custom_target(semloc_stages)
foreach(src ${SEMLOC_STAGE_SOURCES})
  get_filename_component(stage ${src} NAME_WE)
  add_executable(${stage} ${src})
  target_link_libraries(${stage} PRIVATE semloc_cli)
  add_dependencies(semloc_stages ${stage})
  list(APPEND SEMLOC_STAGES ${stage})
endforeach()
set(SEMLOC_STAGES ${SEMLOC_STAGES} PARENT_SCOPE)
