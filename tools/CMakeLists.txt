# tools/: programs that make data files of the tree, run by hand (never by the build or the
# tests): make_rgb_basis writes brdf/rgb_basis_table.cpp.
add_executable(make_rgb_basis make_rgb_basis.cpp)
target_link_libraries(make_rgb_basis PRIVATE facet_renderer)
set_target_properties(make_rgb_basis PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
