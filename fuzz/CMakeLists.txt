# fuzz/: one libFuzzer executable per parser (fuzz/targets.h), built only with FACET_FUZZ=ON
# and clang (-fsanitize=fuzzer,address,undefined). Lean: brdf/ and compress/ as they are, and
# only the renderer sources the parsers need (scene, geometry, lights, spectra, images,
# merge) and analysis/'s image comparison, not the integrator, the main job or the app. Run them with
# scripts/fuzz.sh (bounded) or bench/fuzz-long.sh (long); fuzz/README.md says how.
set(_r ${PROJECT_SOURCE_DIR}/renderer)
file(GLOB FACET_FUZZ_RENDERER_SOURCES CONFIGURE_DEPENDS
  ${_r}/scene/*.cpp ${_r}/geometry/*.cpp ${_r}/lights/*.cpp ${_r}/materials/*.cpp ${_r}/spectrum/*.cpp
  ${_r}/image/*.cpp ${_r}/merge/*.cpp ${_r}/embree_device.cpp
  ${PROJECT_SOURCE_DIR}/analysis/compare/image_compare.cpp ${PROJECT_SOURCE_DIR}/analysis/compare/error_stats.cpp)
# The image module (OpenImageIO) is linked in, not loaded with dlopen: every byte the EXR
# target feeds goes through instrumented code in the fuzzer's own executable.
add_library(facet_renderer_parsers STATIC ${FACET_FUZZ_RENDERER_SOURCES} ${_r}/image/oiio/image_io_oiio.cpp)
target_compile_definitions(facet_renderer_parsers PUBLIC FACET_IMAGE_IO_STATIC)
target_link_libraries(facet_renderer_parsers PUBLIC facet_compress facet_brdf embree OpenImageIO::OpenImageIO
  tinyobjloader::tinyobjloader nlohmann_json::nlohmann_json)

foreach(t rgl merl merl_reduced fbrdf scene obj exr exr_header)
  add_executable(fuzz_${t} main_libfuzzer.cpp fuzz_util.cpp target_${t}.cpp)
  target_compile_definitions(fuzz_${t} PRIVATE FACET_FUZZ_ENTRY=fuzz_${t})
  if(t STREQUAL "merl_reduced")  # the MERL parser alone: brdf/ is all it needs
    target_link_libraries(fuzz_${t} PRIVATE facet_brdf)
  else()
    target_link_libraries(fuzz_${t} PRIVATE facet_renderer_parsers)
  endif()
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  set_target_properties(fuzz_${t} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endforeach()

# The generator of the binary seeds (run by hand: scripts/fuzz.sh --make-seeds).
add_executable(fuzz_make_seeds make_seeds.cpp)
target_include_directories(fuzz_make_seeds PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(fuzz_make_seeds PRIVATE facet_renderer_parsers)
set_target_properties(fuzz_make_seeds PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
