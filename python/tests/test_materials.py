"""facet.load / Material.eval, pdf, sample: every input format (RGL spectral and RGB, a spectral
pack, MERL, .fbrdf spectral and RGB, a corrected fit) gives exactly the floats `facet eval` prints for the same pairs, off the
grid and at grazing; the sampler's pdf is pdf() and its weight fr*cos/pdf; bad shapes, dtypes,
directions, wavelengths and files are refused the way the command line refuses them."""

import os
import threading

import numpy as np
import pytest

import facet
from conftest import cli_eval, random_pairs, run_cli

KINDS = ["rgl_spectral", "rgl_rgb", "rgl_pack", "merl", "fbrdf_spectral", "fbrdf_rgb", "corrected_fit"]
TABLES = ("rgl", "corrected_fit")  # formats sampled through RGL tables (a corrected fit is decoded to them)


@pytest.mark.parametrize("kind", KINDS)
def test_attributes(materials, kind):
    m = facet.load(materials[kind])
    assert m.format == ("corrected_fit" if kind == "corrected_fit" else kind.split("_")[0])
    rgb = kind in ("rgl_rgb", "merl", "fbrdf_rgb")
    assert m.kind == ("rgb" if rgb else "spectral")
    assert m.bands.dtype == np.float32
    if rgb:
        assert list(m.bands) == [610.0, 550.0, 465.0]
    else:
        assert len(m.bands) == 8 and m.bands[0] == 400.0 and m.bands[-1] == 700.0
    # MERL is isotropic by its format; the plastic's fit is measured isotropic; GGX is not
    assert m.isotropic == (kind in ("merl", "fbrdf_rgb"))
    assert {"rgl": "RGL", "merl": "MERL", "fbrdf": "fbrdf", "corrected_fit": "corrected fit"}[m.format] in m.describe()


@pytest.mark.parametrize("kind", KINDS)
def test_eval_equals_cli(materials, kind, tmp_path):
    wi, wo = random_pairs(2000, seed=3)
    m = facet.load(materials[kind])
    native = m.eval(wi, wo)
    assert native.shape == (2000, 3 if m.kind == "rgb" else 8) and native.dtype == np.float32
    np.testing.assert_array_equal(native, cli_eval(materials[kind], wi, wo, tmp=str(tmp_path)))
    lam = [455.0, 530.0, 605.0, 680.0]
    at = m.eval(wi, wo, wavelengths=lam)
    assert at.shape == (2000, 4)
    np.testing.assert_array_equal(at, cli_eval(materials[kind], wi, wo, lam, tmp=str(tmp_path)))
    # float64 input is the same pairs rounded to float32, as the CLI parses them
    np.testing.assert_array_equal(m.eval(wi.astype(np.float64), wo.astype(np.float64)), native)
    assert np.all(np.isfinite(native)) and np.all(native >= 0)


@pytest.mark.parametrize("kind", KINDS)
def test_sample_and_pdf(materials, kind):
    m = facet.load(materials[kind])
    wi, _ = random_pairs(4000, seed=5, min_cos=0.05)
    u = np.random.default_rng(7).random((4000, 2)).astype(np.float32)
    wo, weight, pdf = m.sample(wi, u)
    ok = pdf > 0
    assert ok.mean() > 0.6  # a failed sample: reflected below the horizon (grazing wi)
    assert np.allclose(np.linalg.norm(wo[ok], axis=1), 1, atol=1e-5)
    # the pdf sample() reports is pdf() at the sampled direction (RGL: to the rounding of its
    # table inversion, a few 1e-4 where the warp is steep; the factored model and MERL's
    # cosine sampling: computed the same way)
    p = m.pdf(wi[ok], wo[ok])
    rel = np.abs(p - pdf[ok]) / pdf[ok]
    assert np.quantile(rel, 0.99) < (1e-3 if m.format in TABLES else 1e-5)
    # the weight is fr·|cos θo| / pdf with fr from eval()
    f = m.eval(wi[ok], wo[ok])
    expect = f * np.abs(wo[ok][:, 2:3]) / pdf[ok][:, None]
    rel = np.abs(weight[ok] - expect) / np.maximum(expect, 1e-6)
    assert np.quantile(rel, 0.99) < (1e-3 if m.format in TABLES else 1e-5)
    assert np.all(weight[~ok] == 0)
    # the same u gives the same directions (the sampler is deterministic)
    np.testing.assert_array_equal(m.sample(wi, u)[0], wo)


def test_threads_and_gil(materials):
    """Two Python threads evaluate at once (the GIL is released) and get the same floats."""
    m = facet.load(materials["fbrdf_spectral"])
    wi, wo = random_pairs(200000, seed=9)
    ref = m.eval(wi, wo)
    out = [None, None]

    def work(k):
        out[k] = m.eval(wi, wo)

    ts = [threading.Thread(target=work, args=(k,)) for k in range(2)]
    for t in ts:
        t.start()
    for t in ts:
        t.join()
    for o in out:
        np.testing.assert_array_equal(o, ref)


def test_bad_arguments(materials):
    m = facet.load(materials["rgl_spectral"])
    wi, wo = random_pairs(10)
    with pytest.raises(ValueError, match=r"wi: expected shape \(N, 3\), got \(10, 2\)"):
        m.eval(wi[:, :2], wo)
    with pytest.raises(ValueError, match=r"wo: expected shape \(10, 3\), got \(9, 3\)"):
        m.eval(wi, wo[:9])
    with pytest.raises(ValueError, match=r"wi: expected a float32 or float64 array .* got dtype int64"):
        m.eval(np.zeros((10, 3), dtype=np.int64), wo)
    with pytest.raises(ValueError, match=r"wi\[0\] = .* has length 2"):
        m.eval(wi * 2, wo)
    with pytest.raises(ValueError, match=r"u: expected shape \(10, 2\)"):
        m.sample(wi, np.zeros((10, 3), np.float32))
    with pytest.raises(ValueError, match=r"u\[0\] .* \[0, 1\)"):
        m.sample(wi, np.full((10, 2), 1.5, np.float32))


def test_bad_wavelength_says_what_the_cli_says(materials):
    path = materials["rgl_spectral"]
    m = facet.load(path)
    wi, wo = random_pairs(4)
    with pytest.raises(facet.Error) as e:
        m.eval(wi, wo, wavelengths=[900.0])
    cli = run_cli("eval", path, "--lambda", "900", check=False)
    assert cli.returncode != 0
    # the same message, the option's name aside
    assert str(e.value).replace("wavelengths", "--lambda") in cli.stderr
    assert "outside what" in str(e.value) and "[400, 700] nm" in str(e.value)


def test_bad_file_says_what_the_cli_says(materials, tmp_path):
    good = open(materials["fbrdf_spectral"], "rb").read()
    bad = tmp_path / "truncated.fbrdf"
    bad.write_bytes(good[: len(good) // 2])
    with pytest.raises(facet.Error) as e:
        facet.load(bad)
    assert "truncated.fbrdf" in str(e.value)
    cli = run_cli("info", bad, check=False)
    assert cli.returncode != 0 and str(e.value) in cli.stderr
    with pytest.raises(facet.Error, match="no such file"):
        facet.load(tmp_path / "missing.bsdf")
    assert isinstance(facet.Error("x"), RuntimeError)
