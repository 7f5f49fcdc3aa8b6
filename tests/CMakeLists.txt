# Every tests/**/*_test.cpp is one GoogleTest executable under CTest; the
# folders mirror core/ (tests/core), the tools (tests/tools) and the whole
# pipeline (tests/pipeline: real executables, real Makefile, tiny data).
find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB_RECURSE SEMLOC_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_library(semloc_testsupport STATIC ${CMAKE_CURRENT_SOURCE_DIR}/support/test_support.cpp)
target_include_directories(semloc_testsupport PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(semloc_testsupport PUBLIC semloc_core GTest::gtest PkgConfig::MATIO)  # tests write .mat files
target_compile_definitions(semloc_testsupport PUBLIC
  SEMLOC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SEMLOC_BIN_DIR="${SEMLOC_BIN_DIR}"
  SEMLOC_KINECT_DIR="${PROJECT_SOURCE_DIR}/tests/data/kinect")

foreach(src ${SEMLOC_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE semloc_testsupport GTest::gtest_main)
  if(src MATCHES "/core/cli/")  # the stages' shell: StageCli, option structs
    target_link_libraries(${name} PRIVATE semloc_cli)
  endif()
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  # stages and tools must exist before tests that run them
  add_dependencies(${name} semloc_stages semloc_tools)
  # a test that cannot run here (GTEST_SKIP, e.g. no SLURM) shows as skipped, not passed
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 1800
    SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
endforeach()
