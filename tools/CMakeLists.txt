# Helper programs: the synthetic building generator, the manifest builder.
add_custom_target(semloc_tools)
file(GLOB SEMLOC_TOOL_DIRS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(d ${SEMLOC_TOOL_DIRS})
  if(IS_DIRECTORY ${d} AND EXISTS ${d}/CMakeLists.txt)
    add_subdirectory(${d})
  endif()
endforeach()
