# renderer/: scene files, meshes, the Embree scene, the spectral path tracer, film and image
# output. Comparing renders, figures and the main job are a layer up, in analysis/.
file(GLOB FACET_RENDERER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/*/*.cpp)
add_library(facet_renderer STATIC ${FACET_RENDERER_SOURCES})
target_link_libraries(facet_renderer PUBLIC facet_compress facet_brdf embree OpenImageIO::OpenImageIO
  tinyobjloader::tinyobjloader nlohmann_json::nlohmann_json)
