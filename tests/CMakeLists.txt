# Catch2 v2 tests: one executable per layer (tests/<layer>/*.cpp), each test case registered
# with ctest. Test cases tagged [slow] are left out of the default run and registered again
# under the ctest label "slow" (run them with: ctest -L slow).
add_library(facet_test_main STATIC support/catch_main.cpp support/chi2.cpp support/test_paths.cpp)
target_link_libraries(facet_test_main PUBLIC Catch2::Catch2 facet_brdf)
target_include_directories(facet_test_main PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(facet_test_main PRIVATE
  FACET_SOURCE_DIR="${PROJECT_SOURCE_DIR}" FACET_BINARY_DIR="${PROJECT_BINARY_DIR}")

foreach(layer brdf compress renderer analysis app fuzz sdk)
  file(GLOB _tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/*.cpp)
  if(_tests)
    add_executable(facet_tests_${layer} ${_tests})
    if(layer STREQUAL "app")
      # The command line: runs the built `facet` (fixtures through the renderer's libraries).
      # OpenImageIO directly: fixtures written around facet's own image code (the image module).
      target_link_libraries(facet_tests_app PRIVATE facet_test_main facet_analysis OpenImageIO::OpenImageIO)
      if(FACET_SANITIZE)  # the image module is linked in there (renderer/CMakeLists.txt)
        target_compile_definitions(facet_tests_app PRIVATE FACET_IMAGE_IO_STATIC)
      endif()
      target_compile_definitions(facet_tests_app PRIVATE FACET_EXECUTABLE="$<TARGET_FILE:facet>")
      add_dependencies(facet_tests_app facet)
      # The kill-at-a-rename shim (support/kill_at_rename.cpp), preloaded into `facet` by the
      # all-or-nothing tests.
      add_library(facet_test_kill_at_rename MODULE support/kill_at_rename.cpp)
      target_link_libraries(facet_test_kill_at_rename PRIVATE ${CMAKE_DL_LIBS})
      # Not instrumented in sanitizer builds: preloaded ahead of the sanitizer runtime, it must
      # not need it (the tests pass ASAN_OPTIONS=verify_asan_link_order=0 for the order).
      target_compile_options(facet_test_kill_at_rename PRIVATE -fno-sanitize=all)
      target_link_options(facet_test_kill_at_rename PRIVATE -fno-sanitize=all)
      target_compile_definitions(facet_tests_app PRIVATE FACET_KILL_SHIM="$<TARGET_FILE:facet_test_kill_at_rename>")
      add_dependencies(facet_tests_app facet_test_kill_at_rename)
    elseif(layer STREQUAL "fuzz")
      # The fuzz targets themselves (fuzz/target_*.cpp), replayed on fuzz/corpus and fuzz/regression.
      file(GLOB _fuzz_targets CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/fuzz/target_*.cpp)
      target_sources(facet_tests_fuzz PRIVATE ${_fuzz_targets} ${PROJECT_SOURCE_DIR}/fuzz/fuzz_util.cpp)
      # OpenImageIO directly: target_exr sets its thread count (the same library the image module uses).
      target_link_libraries(facet_tests_fuzz PRIVATE facet_test_main facet_analysis OpenImageIO::OpenImageIO)
    elseif(layer STREQUAL "sdk")
      # The standalone reader sdk/fbrdf.h against facet's own reader and model.
      target_link_libraries(facet_tests_sdk PRIVATE facet_test_main facet_compress)
    else()
      target_link_libraries(facet_tests_${layer} PRIVATE facet_test_main facet_${layer})
    endif()
    catch_discover_tests(facet_tests_${layer} TEST_SPEC "~[slow]" TEST_PREFIX "${layer}: "
      PROPERTIES TIMEOUT 600)
    add_test(NAME "${layer}: slow tests" COMMAND facet_tests_${layer} "[slow]")
    set_tests_properties("${layer}: slow tests" PROPERTIES LABELS slow TIMEOUT 3000)
    # A test case name with a semicolon would be split by catch_discover_tests and never run.
    add_test(NAME "${layer}: test case names hold no semicolon"
      COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:facet_tests_${layer}> -P ${CMAKE_CURRENT_SOURCE_DIR}/support/check_test_names.cmake)
  endif()
endforeach()

# sdk/example.cpp built with the system compiler and nothing but `-std=c++17 -I sdk` (the
# header must stand alone), run on a fixture and on a corrupt file (tests/sdk/example_check.cmake).
add_test(NAME "sdk: example.cpp builds with -std=c++17 -I sdk alone and prints sane values"
  COMMAND ${CMAKE_COMMAND} -DCXX=${CMAKE_CXX_COMPILER} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${PROJECT_BINARY_DIR}/sdk_example
          -P ${CMAKE_CURRENT_SOURCE_DIR}/sdk/example_check.cmake)
set_tests_properties("sdk: example.cpp builds with -std=c++17 -I sdk alone and prints sane values" PROPERTIES TIMEOUT 300)

# `facet batch` on a real scheduler: a single-node SLURM cluster that the test starts and stops
# (scripts/slurm-cluster.sh: root; installs slurm-wlm's daemons, munge and GNU parallel when
# missing), then the same plans through GNU parallel. Label "slurm": `ctest -L slurm`, .ci/run's
# own stage. It is labelled "slow" too, so that the default suite (ctest -LE slow), which must
# not start daemons or install packages, leaves it out.
add_executable(facet_tests_batch ${CMAKE_CURRENT_SOURCE_DIR}/batch/test_batch_cluster.cpp
                                 ${CMAKE_CURRENT_SOURCE_DIR}/app/facet_cli.cpp)
target_link_libraries(facet_tests_batch PRIVATE facet_test_main facet_analysis)
target_compile_definitions(facet_tests_batch PRIVATE FACET_EXECUTABLE="$<TARGET_FILE:facet>")
add_dependencies(facet_tests_batch facet)
add_test(NAME "batch: SLURM cluster and GNU parallel" COMMAND facet_tests_batch "[slurm]")
set_tests_properties("batch: SLURM cluster and GNU parallel" PROPERTIES LABELS "slurm;slow" TIMEOUT 900)

# The malformed-input catalogue (issue 22): several hundred bad inputs for every input format
# and command, each run through `facet` with a time limit and classified; fails on a crash, a
# hang or a half-written output (tests/catalogue/malformed_inputs.py; run it alone with -v to
# see every case).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME "catalogue: malformed inputs to every command, no crash, hang or half-written output"
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/catalogue/malformed_inputs.py --facet $<TARGET_FILE:facet> --jobs 2)
  set_tests_properties("catalogue: malformed inputs to every command, no crash, hang or half-written output"
    PROPERTIES TIMEOUT 600 LABELS catalogue PROCESSORS 2)
endif()
