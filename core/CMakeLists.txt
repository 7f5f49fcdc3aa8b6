# core/: the one library every stage links (semloc_core), built from layers.
# Each layer is a folder with include/semloc/*.hpp and src/*.cpp, compiled as
# an OBJECT library that sees only its own headers and those of the layers it
# names, so a lower layer cannot include a higher one:
#
#   base      errors, parameters, registries, hashing, parallel loops, files, progress
#   io        clouds (PCD, depth + colour images), HDF5, the artifact schema, manifests, dataset importers,
#             plug-in interfaces
#   geometry  normals, search surfaces, range images, ESF
#   learn     k-means, kernels, folds and validation, metrics, the model artifact
#   report    score reports, SVG plots
#   plugins   the registered detectors, features and classifiers
#   pipeline  the stage-level work behind the executables
#
# and outside the core, linked by the executables only:
#   cli       StageCli (CLI11): option parsing, echo, exit codes
#
# Third-party libraries are PRIVATE unless a layer's headers expose them.
# Sources are globbed: a new plug-in is one file in plugins/src/ and nothing else.

function(semloc_layer name)
  cmake_parse_arguments(L "" "" "LAYERS;PUBLIC_LIBS;PRIVATE_LIBS" ${ARGN})
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/src/*.cpp)
  add_library(semloc_${name} OBJECT ${srcs})
  set_target_properties(semloc_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/include)
    target_include_directories(semloc_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/${name}/include)
  endif()
  list(TRANSFORM L_LAYERS PREPEND semloc_)
  target_link_libraries(semloc_${name} PUBLIC ${L_LAYERS} ${L_PUBLIC_LIBS} PRIVATE ${L_PRIVATE_LIBS})
  target_compile_options(semloc_${name} PRIVATE -Wall -Wextra)
endfunction()

# PCL as an interface target (its CMake config gives variables, not one target).
add_library(semloc_pcl INTERFACE)
target_include_directories(semloc_pcl SYSTEM INTERFACE ${PCL_INCLUDE_DIRS})
target_compile_definitions(semloc_pcl INTERFACE ${PCL_DEFINITIONS})
target_link_libraries(semloc_pcl INTERFACE ${PCL_LIBRARIES})
add_library(semloc_hdf5 INTERFACE)
target_include_directories(semloc_hdf5 SYSTEM INTERFACE ${HDF5_INCLUDE_DIRS})
target_compile_definitions(semloc_hdf5 INTERFACE ${HDF5_DEFINITIONS})
target_link_libraries(semloc_hdf5 INTERFACE ${HDF5_CXX_LIBRARIES} ${HDF5_LIBRARIES})
add_library(semloc_libsvm INTERFACE)
target_include_directories(semloc_libsvm SYSTEM INTERFACE ${LIBSVM_INCLUDE_DIR})
target_link_libraries(semloc_libsvm INTERFACE ${LIBSVM_LIBRARY})
add_library(semloc_liblinear INTERFACE)
target_include_directories(semloc_liblinear SYSTEM INTERFACE ${LIBLINEAR_INCLUDE_DIR})
target_link_libraries(semloc_liblinear INTERFACE ${LIBLINEAR_LIBRARY})

semloc_layer(base PUBLIC_LIBS nlohmann_json::nlohmann_json PRIVATE_LIBS TBB::tbb PkgConfig::XXHASH)
target_compile_definitions(semloc_base PUBLIC SEMLOC_VERSION="${PROJECT_VERSION}")
semloc_layer(io LAYERS base PUBLIC_LIBS semloc_pcl semloc_hdf5 PRIVATE_LIBS ZLIB::ZLIB PkgConfig::STB PkgConfig::TURBOJPEG PkgConfig::MATIO)
semloc_layer(geometry LAYERS io base)
# The pair-feature loops (RadiusGrid, ReplayTable, the pair kernel, the
# FPFH / PFH / PFHRGB descriptors): vectorized (-O3; sqrt without errno; selects
# if-converted, as no FP trap is enabled) and with no fused multiply-add (the
# float operations of PCL, on every target). None of these changes a value,
# and none is an ISA flag: PCL's flags stay the only ones (Eigen alignment).
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(
    ${CMAKE_CURRENT_SOURCE_DIR}/geometry/src/radius_grid.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/geometry/src/radius_normals.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/geometry/src/replay_table.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/geometry/src/pair_kernels.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/geometry/src/pair_descriptors.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/geometry/src/shot.cpp
    PROPERTIES COMPILE_OPTIONS "-O3;-fno-math-errno;-fno-trapping-math;-ffp-contract=off")
endif()
semloc_layer(learn LAYERS io base)
# zlib: index.html's figures, deflated; Cairo: show's frame pictures (PNG)
semloc_layer(report LAYERS learn io base PRIVATE_LIBS ZLIB::ZLIB PkgConfig::CAIRO)
semloc_layer(plugins LAYERS geometry learn io base PRIVATE_LIBS semloc_libsvm semloc_liblinear)
semloc_layer(pipeline LAYERS plugins report geometry learn io base)

# Shared, so that the plug-ins' static registrations are always linked in and
# every registry exists once.
add_library(semloc_core SHARED ${CMAKE_CURRENT_SOURCE_DIR}/version.cpp)
target_link_libraries(semloc_core PUBLIC
  semloc_base semloc_io semloc_geometry semloc_learn semloc_report semloc_plugins semloc_pipeline)

# The command-line shell of the stages; not part of the core.
add_library(semloc_cli STATIC ${CMAKE_CURRENT_SOURCE_DIR}/cli/src/stage.cpp ${CMAKE_CURRENT_SOURCE_DIR}/cli/src/stage_options.cpp)
target_include_directories(semloc_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cli/include)
target_link_libraries(semloc_cli PUBLIC semloc_core CLI11::CLI11 PRIVATE TBB::tbb semloc_pcl)
target_compile_options(semloc_cli PRIVATE -Wall -Wextra)
