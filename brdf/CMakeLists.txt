# brdf/: directions, angle parameterisations, spectra, the BRDF interface, analytic models,
# measured files (RGL .bsdf, MERL .binary) and virtual acquisition. Knows nothing of rendering.
file(GLOB FACET_BRDF_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/*/*.cpp)
add_library(facet_brdf STATIC ${FACET_BRDF_SOURCES})
target_include_directories(facet_brdf PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(facet_brdf PUBLIC TBB::tbb Eigen3::Eigen Threads::Threads)
# Position-independent: linked into the Python module (python/) as well as the executables.
set_target_properties(facet_brdf PROPERTIES POSITION_INDEPENDENT_CODE ON)
