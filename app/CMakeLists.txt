# app/: the `facet` executable; one thin source file per subcommand.
file(GLOB FACET_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(facet ${FACET_APP_SOURCES})
target_link_libraries(facet PRIVATE facet_analysis facet_renderer facet_compress facet_brdf CLI11::CLI11)
set_target_properties(facet PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
