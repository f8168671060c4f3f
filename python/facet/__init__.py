"""facet from Python: measured and compressed BRDFs as numpy-batched materials.

Any material file facet reads -- the RGL database's ``.bsdf`` tensor files (spectral and RGB),
MERL ``.binary`` files, facet's compressed ``.fbrdf`` files and its spectral packs -- loads as
a :class:`Material` with batched ``eval``, ``pdf`` and ``sample``; ``fit``, ``measure``,
``export``, ``pack`` and ``unpack`` are the command line's ``facet fit``, ``facet measure``,
``facet export``, ``facet pack`` and ``facet pack --unpack``. The work runs in facet's
C++ code (the same calls as ``facet eval``, so the same floats), with the GIL released and the
pairs spread over all cores.

Conventions (facet's, ``brdf/brdf.h``): directions are unit vectors in the local shading frame
(z the normal, x the tangent), both pointing away from the surface; ``wi`` is the direction the
material is conditioned on (the camera side when rendering; measured data were acquired
conditioned on it). ``eval`` returns fr *without* the cosine factor. Mitsuba 3's
``BSDF.eval`` and the RGL reference loader (powitacq) return fr * cos(theta_o) instead:
multiply by ``wo[:, 2]`` to compare. Wavelengths are in nm.

Errors: a bad file or argument raises :class:`Error` (a ``RuntimeError``) with the message the
command line prints, naming the file and what is wrong; arrays of the wrong shape or dtype
raise ``ValueError`` naming the argument and the shape expected.

Example::

    import numpy as np, facet
    m = facet.load("out/morpho.fbrdf")
    wi = np.array([[0.0, 0.0, 1.0]]); wo = np.array([[0.6, 0.0, 0.8]])
    fr = m.eval(wi, wo, wavelengths=[450, 550, 650])   # shape (1, 3)
"""

import json as _json

from . import _facet

Error = _facet.Error

__all__ = ["Error", "Material", "load", "fit", "measure", "export", "pack", "correct", "unpack", "preset_names", "model_names"]


class Material:
    """A material file, loaded (see :func:`load`).

    Attributes:
        path: the file.
        format: ``"rgl"``, ``"merl"`` or ``"fbrdf"``.
        kind: ``"spectral"`` (``bands`` are wavelengths in nm) or ``"rgb"`` (three linear sRGB
            channels; ``bands`` holds their nominal wavelengths 610, 550, 465 nm).
        bands: the native bands, a float32 array.
        isotropic: True where the data hold no azimuth (an isotropic RGL file, MERL, a
            compressed material fitted without one).
        two_sided: True if the material looks the same from both sides.
        memory_bytes: what it holds in memory to render (tables, CDFs, lookup tables, every
            band loaded), beside its file's size: a spectral pack or corrected fit holds tables
            over the file's incidences, a compressed fit its bands' tables in float.
    """

    def __init__(self, core):
        self._m = core

    path = property(lambda self: self._m.path)
    format = property(lambda self: self._m.format)
    kind = property(lambda self: self._m.kind)
    bands = property(lambda self: self._m.bands)
    isotropic = property(lambda self: self._m.isotropic)
    two_sided = property(lambda self: self._m.two_sided)
    memory_bytes = property(lambda self: self._m.memory_bytes)

    def describe(self):
        """The multi-line summary of ``facet info`` (format, bands, tables, size, ...)."""
        return self._m.describe()

    def eval(self, wi, wo, wavelengths=None):
        """fr(wi, wo), WITHOUT the cosine factor, as ``facet eval`` prints it.

        Args:
            wi, wo: (N, 3) float32/float64 arrays of unit directions (local frame).
            wavelengths: None for the native bands, or a list of nm within what the file
                covers (a spectral file: its first to last band; RGB data: 360-830 nm, where
                the channels are upsampled to spectra).

        Returns:
            (N, len(bands)) or (N, len(wavelengths)) float32 array. Multiply by
            ``wo[:, 2]`` for fr * cos(theta_o), the value Mitsuba 3 and powitacq return.
        """
        return self._m.eval(wi, wo, None if wavelengths is None else [float(x) for x in wavelengths])

    def pdf(self, wi, wo):
        """The solid-angle density with which :meth:`sample` draws wo given wi: (N,) float32."""
        return self._m.pdf(wi, wo)

    def sample(self, wi, u, wavelengths=None):
        """Draw wo given wi with the renderer's own sampler.

        Args:
            wi: (N, 3) unit directions; u: (N, 2) points in [0, 1)^2.
            wavelengths: as for :meth:`eval`.

        Returns:
            (wo, weight, pdf): wo (N, 3); weight = fr * |cos(theta_o)| / pdf per band
            (N, bands), the path tracer's throughput factor; pdf (N,). A failed sample has
            pdf 0 and weight 0.
        """
        return self._m.sample(wi, u, None if wavelengths is None else [float(x) for x in wavelengths])

    def __repr__(self):
        return "facet.Material(%r: %s, %s, %d bands%s)" % (
            self.path, self.format, self.kind, len(self.bands), ", isotropic" if self.isotropic else "")


def load(path, lambda_min=None, lambda_max=None):
    """Load a ``.bsdf``, ``.binary`` or ``.fbrdf`` file as a :class:`Material`.

    ``lambda_min``/``lambda_max`` (nm) keep only the bands a spectral RGL file needs there (plus
    one neighbour each side), as ``facet fit --lambda-min/--lambda-max`` do.
    """
    return Material(_facet.load(str(path), 0.0 if lambda_min is None else float(lambda_min),
                                1e30 if lambda_max is None else float(lambda_max)))


def fit(path, preset="default", out=None, target_error=None, progress=False, threads=0,
        lambda_min=None, lambda_max=None, validation_pairs=16384):
    """Compress a material file into the factored model, as ``facet fit`` does.

    Args:
        path: the material file (``.bsdf``, ``.binary``, ``.fbrdf``).
        preset: ``"paper"``, ``"tiny"``, ``"default"`` or ``"fine"`` (see :func:`preset_names`).
        out: where to write the ``.fbrdf`` (None: nothing is written).
        target_error: instead of ``preset``, the smallest preset of tiny < default < fine whose
            BRDF-space error (nrmse_cos on the validation pairs) is at most this.
        progress: print the command line's progress bars (and the presets tried) on stderr.
        threads: worker threads (0: all cores).

    Returns:
        The fit report as a dict (what ``facet fit --report`` writes to fit_report.json,
        without the per-sweep traces): sizes, ratio, errors, times, the grid, the lobes.
    """
    return _json.loads(_facet.fit(str(path), preset, None if out is None else str(out),
                                  None if target_error is None else float(target_error), bool(progress),
                                  int(threads), 0.0 if lambda_min is None else float(lambda_min),
                                  1e30 if lambda_max is None else float(lambda_max), int(validation_pairs)))


def measure(model, params=None, preset="small", out=None, rgb=False, isotropic=False, reduction=1,
            merl_max_theta=90.0, progress=False):
    """Virtual acquisition of an analytic model into a measured file, as ``facet measure``.

    Args:
        model: a name of :func:`model_names` (``"ggx_conductor"``, ``"plastic"``, ``"morpho"``, ...).
        params: a dict of the model's parameters, e.g. ``{"metal": "gold", "alpha": 0.2}``.
        preset: the acquisition grid, ``"database"`` (as the RGL database, ~111 MB spectral) or
            ``"small"``.
        out: the file to write: ``.bsdf`` (RGL) or ``.binary`` (MERL, isotropic RGB).
        merl_max_theta: MERL output: cells with theta_i or theta_o beyond this (degrees, 1 to
            90) are written as no-data, as ``facet measure --merl-max-theta``.

    Returns:
        dict with path, format, layout, bytes, seconds.
    """
    if out is None:
        raise ValueError("out: give the file to write (.bsdf or .binary)")
    p = {str(k): str(v) for k, v in (params or {}).items()}
    return _facet.measure(str(model), p, preset, str(out), bool(rgb), bool(isotropic), int(reduction),
                          float(merl_max_theta), bool(progress))


def export(path, out, preset="database", progress=False):
    """Write any material file as an RGL ``.bsdf`` or a MERL ``.binary``, as ``facet export``.

    Spectral where the input is spectral (its own bands), RGB where it is RGB, isotropic where
    it is; MERL for isotropic materials only. Returns a dict with path, format, layout, bytes,
    seconds.
    """
    return _facet.export(str(path), str(out), preset, bool(progress))


def pack(path, out, rank=6, norm="cie"):
    """Re-encode a spectral RGL ``.bsdf`` as a spectral pack, as ``facet pack``: its own tables,
    its spectra as a rank-``rank`` basis across bands (``norm`` "cie": fitted where the eye
    looks under D65; "flat": every band alike), f16 coefficients. ``load`` reads the pack as it
    reads the file. Returns a dict with path, bytes, rank, bands, row_rel_rms and row_rel_p99
    (the spectra rows' relative error, every band alike) and vndf_stored.
    """
    return _facet.pack(str(path), str(out), int(rank), str(norm))


def correct(path, fit, out, grid=8):
    """A corrected fit, as ``facet pack PATH --fit FIT --correction GRID``: the fit ``fit`` (an
    ``.fbrdf`` of the RGL file ``path``) seen through the file's own parameterisation, times a
    luminance correction of ``grid`` x ``grid`` per incidence. ``load`` reads it (decoded to the
    file's tables). Returns a dict with path, bytes, fit_bytes, grid, bands, incidences and
    log_rms_before / log_rms_after (the luminance's ln ratio to the file, RMS over nodes).
    """
    return _facet.correct(str(path), str(fit), str(out), int(grid))


def unpack(path, out):
    """Decode a spectral pack or corrected fit into a plain RGL ``.bsdf`` (for pbrt-v4 and
    Mitsuba 3), as ``facet pack --unpack``; returns the bytes written."""
    return _facet.unpack(str(path), str(out))


def preset_names():
    """The compression presets ``fit`` accepts."""
    return list(_facet.preset_names())


def model_names():
    """The analytic models ``measure`` accepts."""
    return list(_facet.model_names())
