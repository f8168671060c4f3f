# analysis/: what the main job measures and shows, above the renderer and the compressor —
# image comparison (relative error, the compression error apart from Monte-Carlo noise,
# summary statistics), heatmaps and plots (gnuplot), and `facet run` itself (run/).
file(GLOB FACET_ANALYSIS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/*.cpp)
add_library(facet_analysis STATIC ${FACET_ANALYSIS_SOURCES})
target_link_libraries(facet_analysis PUBLIC facet_renderer facet_compress facet_brdf nlohmann_json::nlohmann_json)
