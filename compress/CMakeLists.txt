# compress/: Rusinkiewicz resampling, fit weights, the factored microfacet model, the fitter,
# the .fbrdf format and BRDF-space error metrics. Knows nothing of Embree or images.
file(GLOB FACET_COMPRESS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/*/*.cpp)
add_library(facet_compress STATIC ${FACET_COMPRESS_SOURCES})
target_link_libraries(facet_compress PUBLIC facet_brdf nlohmann_json::nlohmann_json)
