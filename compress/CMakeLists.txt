# compress/: Rusinkiewicz resampling, fit weights, the factored microfacet model, the fitter,
# the .fbrdf format and BRDF-space error metrics. Knows nothing of Embree or images.
file(GLOB FACET_COMPRESS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/*/*.cpp)
add_library(facet_compress STATIC ${FACET_COMPRESS_SOURCES})
target_link_libraries(facet_compress PUBLIC facet_brdf nlohmann_json::nlohmann_json)
# Position-independent: linked into the Python module (python/) as well as the executables.
set_target_properties(facet_compress PROPERTIES POSITION_INDEPENDENT_CODE ON)
