# Benchmarks: run on demand (scripts/bench.sh), never part of the test suite.
file(GLOB FACET_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src ${FACET_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  if(name STREQUAL "bench_sdk_eval")  # the standalone reader against facet's model: no renderer
    target_link_libraries(${name} PRIVATE facet_compress facet_brdf)
  else()
    target_link_libraries(${name} PRIVATE facet_analysis facet_renderer facet_compress facet_brdf)
  endif()
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endforeach()
