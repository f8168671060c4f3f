"""Shared fixtures of the Python module's tests: small materials of every input format (an RGL
spectral and an RGL RGB file, a MERL file, compressed .fbrdf files of both), made once per test
session with facet's own virtual acquisition, and the `facet` executable to compare against."""

import os
import subprocess

import numpy as np
import pytest

import facet

FACET = os.environ.get("FACET_EXECUTABLE", "facet")


def run_cli(*args, check=True):
    """Run the facet executable (quiet); returns the CompletedProcess."""
    return subprocess.run([FACET, "-q", *map(str, args)], capture_output=True, text=True, check=check)


def random_pairs(n, seed=1, min_cos=0.0):
    """n (wi, wo) pairs of unit directions, uniform over the upper hemisphere (cos >= min_cos),
    as float32, the last 5 % within 1 degree of grazing."""
    rng = np.random.default_rng(seed)

    def dirs(m):
        z = min_cos + (1 - min_cos) * rng.random(m)
        z[-max(1, m // 20):] = np.cos(np.radians(89.0 + rng.random(max(1, m // 20))))
        phi = 2 * np.pi * rng.random(m)
        s = np.sqrt(np.maximum(0.0, 1 - z * z))
        return np.stack([s * np.cos(phi), s * np.sin(phi), z], 1).astype(np.float32)

    return dirs(n), dirs(n)


def cli_eval(path, wi, wo, wavelengths=None, tmp=None):
    """`facet eval` of the pairs (written with 9 significant digits, float32's round trip)."""
    pairs = os.path.join(tmp, "pairs.txt")
    np.savetxt(pairs, np.hstack([wi, wo]), fmt="%.9g")
    args = ["eval", path, pairs]
    for lam in wavelengths or []:
        args += ["--lambda", lam]
    out = run_cli(*args).stdout
    rows = [line for line in out.splitlines() if not line.startswith("#")]
    return np.loadtxt(rows, dtype=np.float64, ndmin=2).astype(np.float32)


@pytest.fixture(scope="session")
def materials(tmp_path_factory):
    d = tmp_path_factory.mktemp("materials")
    files = {
        "rgl_spectral": str(d / "ggx.bsdf"),
        "rgl_rgb": str(d / "ggx_rgb.bsdf"),
        "rgl_pack": str(d / "ggx.pack.bsdf"),
        "merl": str(d / "plastic.binary"),
        "fbrdf_spectral": str(d / "ggx.fbrdf"),
        "fbrdf_rgb": str(d / "plastic.fbrdf"),
        "corrected_fit": str(d / "ggx.corrected.bsdf"),
    }
    gold = {"metal": "gold", "alpha_x": 0.15, "alpha_y": 0.3}
    facet.measure("ggx_conductor", gold, "small", files["rgl_spectral"])
    facet.measure("ggx_conductor", gold, "small", files["rgl_rgb"], rgb=True)
    facet.measure("plastic", {"alpha": 0.1, "albedo": 0.4}, "small", files["merl"])
    # every band of the file (--band-tol 0): the tests compare the fit's bands with the file's
    run_cli("fit", files["rgl_spectral"], "-o", files["fbrdf_spectral"], "--preset", "tiny", "--band-tol", "0")
    run_cli("pack", files["rgl_spectral"], "-o", files["rgl_pack"], "--rank", "4")
    run_cli("pack", files["rgl_spectral"], "--fit", files["fbrdf_spectral"], "--correction", "4", "-o", files["corrected_fit"])
    run_cli("fit", files["merl"], "-o", files["fbrdf_rgb"], "--preset", "tiny", "--validation-pairs", "2048")
    files["dir"] = str(d)
    return files
