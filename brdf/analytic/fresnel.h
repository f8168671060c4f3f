// Fresnel reflectance for unpolarised light arriving from air (n = 1): exact formulas for a
// conductor with complex index η = n + ik and for a dielectric with real index η (Born & Wolf,
// "Principles of Optics", §1.5 and §14.2). Evaluated in double; finite for every cos θ in
// [0, 1] (cos θ = 0 gives 1) and for k = 0.
#pragma once

namespace facet {

/// Unpolarised reflectance (|r_s|² + |r_p|²)/2 of a conductor, η = eta + i·k, at incidence
/// cos θ (clamped to [0, 1]).
double fresnel_conductor(double cos_theta, double eta, double k);

/// Unpolarised reflectance of a dielectric interface with relative index eta (> 0) for light
/// arriving from the outside at cos θ (clamped to [0, 1]); total internal reflection (eta < 1)
/// gives 1.
double fresnel_dielectric(double cos_theta, double eta);

}  // namespace facet
