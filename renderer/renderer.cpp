// PLACEHOLDER so the renderer library has a source until issue 4 lands.
namespace facet::render {}
