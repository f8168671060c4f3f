// Loop subdivision of triangle meshes (Loop 1987, "Smooth Subdivision Surfaces Based on
// Triangles", with Loop's vertex weight β(n) = (5/8 − (3/8 + cos(2π/n)/4)²)/n; boundary and
// non-manifold edges use the cubic B-spline boundary rules). A scene's OBJ shape may ask for
// it ("subdivide": N) to round off a coarse mesh's silhouette — where the paper's grazing-
// angle error concentrates — or to give the renderer benchmark a dense mesh.
#pragma once

#include "renderer/geometry/mesh.h"

namespace facet::render {

/// `levels` rounds of subdivision: 4^levels times the triangles. Positions move towards the
/// limit surface; UVs (if any) are interpolated linearly; normals are recomputed (smooth,
/// area-weighted) when `smooth_normals`, else left empty (flat shading).
TriangleMesh loop_subdivide(const TriangleMesh& mesh, int levels, bool smooth_normals = true);

}  // namespace facet::render
