# cmake -DCTEST=ctest -DBUILD_DIR=build -DKINDS=unit,pipeline,faults,tools -P check_labels.cmake
#
# The test TestLabels: every test CTest knows in BUILD_DIR has exactly one of
# the labels KINDS (tests/CMakeLists.txt gives them from the test's folder; an
# add_test elsewhere must set LABELS itself). Lists the offenders.
cmake_minimum_required(VERSION 3.20)
set(kinds_text "${KINDS}")  # unit,pipeline,faults,tools
string(REPLACE "," ";" KINDS "${KINDS}")

# The names of the tests `ctest -N ARGS...` lists.
function(tests_listed out)
  execute_process(COMMAND ${CTEST} --test-dir ${BUILD_DIR} -N ${ARGN}
                  OUTPUT_VARIABLE text RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "ctest -N ${ARGN} failed (${rc})")
  endif()
  string(REGEX MATCHALL "Test +#[0-9]+: [^\n]+" lines "${text}")
  set(names)
  foreach(l ${lines})
    string(REGEX REPLACE "^Test +#[0-9]+: " "" n "${l}")
    list(APPEND names "${n}")
  endforeach()
  set(${out} ${names} PARENT_SCOPE)
endfunction()

tests_listed(all)
list(LENGTH all n_all)
if(n_all EQUAL 0)
  message(FATAL_ERROR "no tests found in ${BUILD_DIR}")
endif()

set(problems)
set(seen)
set(summary)
foreach(kind ${KINDS})
  tests_listed(these -L "^${kind}$")
  list(LENGTH these n)
  string(APPEND summary " ${kind} ${n}")
  foreach(t ${these})
    if(t IN_LIST seen)
      list(APPEND problems "${t}: more than one of the labels ${kinds_text}")
    endif()
  endforeach()
  list(APPEND seen ${these})
endforeach()
foreach(t ${all})
  if(NOT t IN_LIST seen)
    list(APPEND problems "${t}: none of the labels ${kinds_text}")
  endif()
endforeach()

message(STATUS "${n_all} tests:${summary}")
if(problems)
  list(JOIN problems "\n  " text)
  message(FATAL_ERROR "tests without exactly one kind (docs/testing.md):\n  ${text}")
endif()
