# ctest registers each Catch2 test case by name through a CMake list (catch_discover_tests:
# CatchAddTests.cmake turns the listing's lines into a list), so a name with a semicolon is
# split in two and neither half runs, silently. Run by ctest per test executable:
#   cmake -DEXE=facet_tests_LAYER -P check_test_names.cmake
# fails naming every test case whose name holds one.
if(NOT EXE)
  message(FATAL_ERROR "check_test_names.cmake: give -DEXE=<test executable>")
endif()
execute_process(COMMAND ${EXE} --list-test-names-only OUTPUT_VARIABLE names RESULT_VARIABLE rc)
if(NOT rc MATCHES "^[0-9]+$")
  message(FATAL_ERROR "${EXE} --list-test-names-only: ${rc}")
endif()
# Mark the semicolons before anything treats the text as a list.
string(REPLACE ";" "<semicolon>" names "${names}")
string(REGEX MATCHALL "[^\n]*<semicolon>[^\n]*" bad "${names}")
if(bad)
  list(LENGTH bad n)
  string(REPLACE ";" "\n  " shown "${bad}")
  message(FATAL_ERROR "${EXE}: ${n} test case name(s) hold a semicolon, which ctest splits "
                      "(neither half runs); rename them:\n  ${shown}")
endif()
string(REGEX MATCHALL "\n" lines "${names}")
list(LENGTH lines n)
message(STATUS "${EXE}: ${n} test case names, none with a semicolon")
