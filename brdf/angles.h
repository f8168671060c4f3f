// Angle parameterisations of direction pairs:
//  - Rusinkiewicz 1998 half/difference angles (θh, φh, θd, φd), used by MERL files and by the
//    factored model's grid;
//  - the square ↔ angle maps of Dupuy & Jakob 2018's RGL files (θ = u²·π/2, φ = (2u − 1)·π).
#pragma once

#include "brdf/vec.h"

namespace facet {

struct HalfDiff {
  float theta_h = 0, phi_h = 0, theta_d = 0, phi_d = 0;
};

/// (wi, wo) → (θh, φh, θd, φd). h = normalize(wi + wo); d = R_y(−θh)·R_z(−φh)·wi.
/// φh, φd ∈ (−π, π]. At θh = 0 φh is undefined and returned as atan2 of a (near-)zero vector;
/// the pair is still reproduced by half_diff_to_dirs. wi ≈ −wo (θd → π/2) gives h from the
/// normalised sum, which may be (0,0,0): then θh = 0 is returned.
HalfDiff dirs_to_half_diff(const Vec3& wi, const Vec3& wo);

/// (θh, φh, θd, φd) → (wi, wo): wi = R_z(φh)·R_y(θh)·d(θd, φd), wo = 2(wi·h)h − wi.
void half_diff_to_dirs(const HalfDiff& a, Vec3& wi, Vec3& wo);

/// Rotate v about z by angle a, and about y by angle a (right-handed).
Vec3 rotate_z(const Vec3& v, float a);
Vec3 rotate_y(const Vec3& v, float a);

// RGL square maps (REFERENCES.md §1).
inline float rgl_theta_to_u(float theta) { return std::sqrt(std::max(0.f, theta) * (2.f / kPi)); }
inline float rgl_u_to_theta(float u) { return u * u * (kPi * 0.5f); }
inline float rgl_phi_to_u(float phi) { return (phi + kPi) * (0.5f / kPi); }
inline float rgl_u_to_phi(float u) { return (2.f * u - 1.f) * kPi; }

}  // namespace facet
