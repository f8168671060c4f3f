// Per-pixel relative error of a render with the compressed material against the reference
// render with the measured one, on luminance, and its statistics over the object's pixels, also
// split into pixels whose view or light direction is near grazing and the rest (the factored
// model's known weak spot, METHOD.md).
//
// Relative error of pixel i:  e_i = |Yc_i - Yr_i| / max(Yr_i, floor), Y = Rec. 709 luminance of
// the linear RGB. The floor keeps near-black pixels (shadowed parts, lobes pointing away) from
// turning render noise into huge relative errors: by default it is 5 % of the mean reference
// luminance over the object pixels, i.e. a pixel darker than that has its error measured
// against that level; an absolute floor can be given instead.
//
// Object pixels (the mask): given explicitly, else the reference's alpha channel if it has
// one (alpha >= 0.5), else every pixel.
// PSNR = 10 log10(peak^2 / MSE) with MSE on linear luminance; peak = the largest reference
// luminance over the object pixels by default (or 1, an option). The grazing and rest
// statistics use the same floor and peak as the whole object.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "analysis/compare/error_stats.h"
#include "renderer/image/image.h"

namespace facet::analysis {

using namespace facet::render;  // the layer below: images, renders, scenes

enum class PsnrPeak { max_reference, one };

/// cos 80°: a direction whose cosine to the normal is below this is near grazing.
inline constexpr double kGrazingCos = 0.17364817766693033;

struct CompareOptions {
  double floor_fraction = 0.05;  // floor = this × mean reference luminance over the mask
  double floor_absolute = 0.0;   // > 0: use this absolute luminance floor instead
  PsnrPeak psnr_peak = PsnrPeak::max_reference;
  std::string reference_name = "reference";    // named in error messages and reports
  std::string compressed_name = "compressed";
};

/// Which pixels count, and which of them are near grazing. Empty vectors: the defaults above
/// (object) and no grazing split (grazing). Entries are 0 or 1, one per pixel, row-major.
struct PixelMasks {
  std::vector<uint8_t> object;
  std::string object_name = "mask";
  std::vector<uint8_t> grazing;
  std::string grazing_name = "grazing flags";
};

struct CompareResult {
  std::string reference_name, compressed_name;
  int width = 0, height = 0;
  std::vector<float> relative_error;  // e_i per pixel, row-major; 0 outside the mask
  std::vector<uint8_t> mask;          // 1 = object pixel
  std::vector<uint8_t> grazing;       // empty when no grazing flags were given
  std::string mask_source;            // where the mask came from, in words
  double floor = 0.0;                 // the absolute luminance floor that was used
  std::string floor_rule;             // how it was chosen, in words
  double psnr_peak = 1.0;             // the peak luminance that was used
  std::string psnr_peak_rule;
  ErrorStats all;                     // over the object pixels
  std::optional<ErrorStats> near_grazing, rest;  // when grazing flags were given
};

/// Compare `compressed` against `reference` (same size; RGB or RGBA, linear). Throws
/// facet::Error naming the image or argument on: size mismatch, a NaN or infinite pixel, a mask
/// of the wrong size or with no pixel set, a non-positive floor, a reference that is black over
/// the mask while the floor is relative to its mean.
CompareResult compare_images(const Image& reference, const Image& compressed,
                             const CompareOptions& options = {}, const PixelMasks& masks = {});

/// Mask from an image: its alpha channel if it has one, else its luminance; set where >= 0.5.
/// Throws on NaN values, naming `name`.
std::vector<uint8_t> mask_from_image(const Image& mask, const std::string& name);

/// Grazing flags from per-pixel cosines of the view and the light direction to the shading
/// normal at the first hit — the one definition of "near grazing" in facet (the report's split,
/// `facet compare --cosines`): grazing where |cos_view| < cos_limit, or where the pixel has a
/// light cosine and |cos_light| < cos_limit. A light cosine of exactly 0 means "no light
/// sample above the horizon" (RenderResult::cos_light writes 0 there): the pixel is then
/// judged by its view cosine alone. Pixels without a hit should carry any finite value; they
/// lie outside the mask. Throws on a size mismatch or a NaN, naming `name`.
std::vector<uint8_t> grazing_from_cosines(const std::vector<float>& cos_view,
                                          const std::vector<float>& cos_light,
                                          const std::string& name = "cosines",
                                          double cos_limit = kGrazingCos);
/// The same from images: channel 0 of each.
std::vector<uint8_t> grazing_from_cosines(const Image& cos_view, const Image& cos_light,
                                          const std::string& name = "cosines",
                                          double cos_limit = kGrazingCos);
/// The same from one image holding cos_view in R and cos_light in G.
std::vector<uint8_t> grazing_from_cosine_image(const Image& cosines, const std::string& name,
                                               double cos_limit = kGrazingCos);

}  // namespace facet::analysis
