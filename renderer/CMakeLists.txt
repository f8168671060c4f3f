# renderer/: scene files, meshes, the Embree scene, the spectral path tracer, film and image
# output. Comparing renders, figures and the main job are a layer up, in analysis/.
file(GLOB FACET_RENDERER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/*/*.cpp)
add_library(facet_renderer STATIC ${FACET_RENDERER_SOURCES})
target_link_libraries(facet_renderer PUBLIC facet_compress facet_brdf embree
  tinyobjloader::tinyobjloader nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})

# The image module: OpenImageIO behind renderer/image/image_io_module.h, loaded with dlopen on
# the first image read or write (so that commands touching no image never map OpenImageIO and
# its dependencies). It sits beside the executables in bin/, where the loader looks first.
if(FACET_SANITIZE)
  # The sanitizer build links the module in (FACET_IMAGE_IO_STATIC, as the fuzz build does):
  # LeakSanitizer of this toolchain (GCC 12, glibc 2.36) crashes in its exit-time tracer
  # ("Tracer caught signal 11") in some of the processes that dlopen'ed OpenImageIO, which
  # fails tests at random; linked in, OpenImageIO is traced like any other library.
  target_sources(facet_renderer PRIVATE image/oiio/image_io_oiio.cpp)
  target_compile_definitions(facet_renderer PRIVATE FACET_IMAGE_IO_STATIC)
  target_link_libraries(facet_renderer PUBLIC OpenImageIO::OpenImageIO)
else()
  add_library(facet_image_io MODULE image/oiio/image_io_oiio.cpp)
  target_include_directories(facet_image_io PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(facet_image_io PRIVATE OpenImageIO::OpenImageIO)
  set_target_properties(facet_image_io PROPERTIES PREFIX "lib" OUTPUT_NAME facet_image_io
    LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin CXX_VISIBILITY_PRESET hidden)
  # Whatever links the renderer can read and write images once it is built.
  add_dependencies(facet_renderer facet_image_io)
endif()
