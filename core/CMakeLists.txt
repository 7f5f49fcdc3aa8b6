# One library that every stage links. Sources are globbed so that a new
# plug-in is one file in core/plugins/ and nothing else.
file(GLOB SEMLOC_CORE_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/plugins/*.cpp)

# Shared, so that the plug-ins' static registrations are always linked in.
add_library(semloc_core SHARED ${SEMLOC_CORE_SOURCES})
target_include_directories(semloc_core PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/include ${PCL_INCLUDE_DIRS} ${LIBSVM_INCLUDE_DIR})
target_include_directories(semloc_core SYSTEM PUBLIC ${HDF5_INCLUDE_DIRS})
target_compile_definitions(semloc_core PUBLIC ${PCL_DEFINITIONS} ${HDF5_DEFINITIONS}
  SEMLOC_VERSION="${PROJECT_VERSION}")
target_link_libraries(semloc_core PUBLIC
  ${PCL_LIBRARIES} ${HDF5_LIBRARIES} ${HDF5_CXX_LIBRARIES}
  nlohmann_json::nlohmann_json TBB::tbb CLI11::CLI11
  PRIVATE PkgConfig::XXHASH ${LIBSVM_LIBRARY})
target_compile_options(semloc_core PRIVATE -Wall -Wextra)
