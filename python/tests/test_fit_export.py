"""facet.fit, facet.measure, facet.export, facet.pack from Python: the fit equals `facet fit` on the same
input (the same model: the same floats at every pair; the same sizes and errors in the report),
--target-error's ladder, the measured and exported files readable and what they say they are
(a MERL file measured with merl_max_theta the CLI's own, byte for byte),
and the example script of python/examples/ runs."""

import os
import subprocess
import sys

import numpy as np
import pytest

import facet
from conftest import random_pairs, run_cli


def test_fit_equals_cli(materials, tmp_path):
    src = materials["rgl_spectral"]
    py_out, cli_out = tmp_path / "py.fbrdf", tmp_path / "cli.fbrdf"
    report = facet.fit(src, preset="tiny", out=py_out)
    run_cli("fit", src, "-o", cli_out, "--preset", "tiny")
    a, b = facet.load(py_out), facet.load(cli_out)
    wi, wo = random_pairs(3000, seed=11)
    np.testing.assert_array_equal(a.eval(wi, wo), b.eval(wi, wo))
    cli_report = facet.fit(src, preset="tiny")  # no file written
    assert report["preset"] == "tiny"
    # the files differ only in the fit summary stored inside (its times)
    assert abs(os.path.getsize(py_out) - os.path.getsize(cli_out)) < 64
    assert report["error"] == cli_report["error"]
    assert 0 < report["error"]["overall"]["nrmse_cos"] < 1


def test_fit_target_error(materials):
    src = materials["rgl_spectral"]
    loose = facet.fit(src, target_error=10.0)
    assert loose["preset"] == "tiny"  # the smallest of the ladder already meets it
    with pytest.raises(facet.Error, match="no preset reaches it"):
        facet.fit(src, target_error=1e-9, validation_pairs=2048)
    with pytest.raises(facet.Error, match="unknown preset|preset"):
        facet.fit(src, preset="huge")


def test_measure_and_export(materials, tmp_path):
    r = facet.measure("lambertian", {"albedo": 0.5}, "small", tmp_path / "l.bsdf", isotropic=True)
    assert r["format"] == "rgl" and r["bytes"] == os.path.getsize(tmp_path / "l.bsdf")
    lam = facet.load(tmp_path / "l.bsdf")
    wi, wo = random_pairs(500, seed=2, min_cos=0.2)
    f = lam.eval(wi, wo)
    assert lam.isotropic and f.shape == (500, 8)
    assert abs(np.median(f) / (0.5 / np.pi) - 1) < 0.02  # the acquisition interpolates between its nodes
    e = facet.export(materials["fbrdf_spectral"], tmp_path / "x.bsdf", preset="small")
    assert e["format"] == "rgl" and "8 bands" in e["layout"]
    x = facet.load(tmp_path / "x.bsdf")
    assert x.kind == "spectral" and list(x.bands) == list(facet.load(materials["fbrdf_spectral"]).bands)
    m = facet.export(materials["fbrdf_rgb"], tmp_path / "p.binary")
    assert m["format"] == "merl" and facet.load(tmp_path / "p.binary").isotropic
    with pytest.raises(facet.Error, match="anisotropic material cannot be written as MERL"):
        facet.export(materials["fbrdf_spectral"], tmp_path / "g.binary")
    with pytest.raises(facet.Error, match="unknown output format"):
        facet.measure("lambertian", {}, "small", tmp_path / "l.txt")
    with pytest.raises(facet.Error, match="unknown model|lambertianx"):
        facet.measure("lambertianx", {}, "small", tmp_path / "l.bsdf")


def test_measure_merl_max_theta_as_cli(tmp_path):
    # the same file as `facet measure --merl-max-theta` (one measure_model behind both)
    py, cli = tmp_path / "py.binary", tmp_path / "cli.binary"
    facet.measure("plastic", {"alpha": 0.2}, "small", py, merl_max_theta=60)
    run_cli("measure", "--model", "plastic", "--param", "alpha=0.2", "--merl-max-theta", "60", "-o", cli)
    assert py.read_bytes() == cli.read_bytes()
    full = tmp_path / "full.binary"
    facet.measure("plastic", {"alpha": 0.2}, "small", full)
    assert full.read_bytes() != py.read_bytes()  # the angle was applied: more no-data cells
    with pytest.raises(facet.Error, match="expected 1 to 90"):
        facet.measure("plastic", {}, "small", tmp_path / "bad.binary", merl_max_theta=100)


def test_example_script(materials, tmp_path):
    script = os.path.join(os.environ.get("FACET_SOURCE_DIR", "."), "python", "examples", "plot_slice.py")
    png = tmp_path / "slice.png"
    subprocess.run([sys.executable, script, materials["rgl_spectral"], materials["fbrdf_spectral"], "-o", str(png)],
                   check=True, capture_output=True, text=True, env=dict(os.environ, MPLBACKEND="Agg"))
    assert png.stat().st_size > 10000


def test_pack_equals_cli(materials, tmp_path):
    """facet.pack writes the file `facet pack` writes, byte for byte; it loads and evaluates as
    the CLI's does; facet.unpack gives the plain .bsdf `facet pack --unpack` gives; wrong
    inputs are refused naming the file."""
    src = materials["rgl_spectral"]
    py_out, cli_out = tmp_path / "py.pack.bsdf", tmp_path / "cli.pack.bsdf"
    r = facet.pack(src, py_out, rank=3)
    run_cli("pack", src, "-o", cli_out, "--rank", "3")
    assert open(py_out, "rb").read() == open(cli_out, "rb").read()
    assert r["bytes"] == os.path.getsize(py_out) and r["rank"] == 3 and r["bands"] == 8
    assert r["row_rel_rms"] > 0 and r["row_rel_p99"] > 0  # rank 3 of 8 bands of a gold Fresnel: not exact
    m = facet.load(py_out)
    assert m.format == "rgl" and "spectral pack" in m.describe()
    wi, wo = random_pairs(2000, seed=13)
    np.testing.assert_array_equal(m.eval(wi, wo), facet.load(cli_out).eval(wi, wo))
    plain = tmp_path / "plain.bsdf"
    assert facet.unpack(py_out, plain) == os.path.getsize(plain)
    run_cli("pack", "--unpack", cli_out, "-o", tmp_path / "cli_plain.bsdf")
    assert open(plain, "rb").read() == open(tmp_path / "cli_plain.bsdf", "rb").read()
    # Loaded, a pack keeps its basis and sums it where a value is looked up, from coefficients
    # interpolated there; the plain file interpolates the decoded spectra. The two are the same
    # linear map but for float rounding (sums of 16 corners × 3 terms: 1e-5 of the value) and
    # the clamp at 0 of a decoded value, which only lowers the pack's (the clamp of a mean is at
    # most the mean of the clamps); this rank-3 gold decodes to nothing negative near these pairs.
    f_plain, f_pack = facet.load(plain).eval(wi, wo), m.eval(wi, wo)
    assert np.all(f_pack <= f_plain * (1 + 1e-5) + 1e-7)
    np.testing.assert_allclose(f_pack, f_plain, rtol=1e-5, atol=1e-7)
    with pytest.raises(facet.Error, match="ggx_rgb.bsdf.*RGB"):
        facet.pack(materials["rgl_rgb"], tmp_path / "x.bsdf")
    with pytest.raises(facet.Error, match="not a spectral pack"):
        facet.unpack(src, tmp_path / "y.bsdf")
    with pytest.raises(facet.Error, match="norm"):
        facet.pack(src, tmp_path / "z.bsdf", norm="blue")
    assert not os.path.exists(tmp_path / "x.bsdf") and not os.path.exists(tmp_path / "y.bsdf")


def test_correct_equals_cli(materials, tmp_path):
    """facet.correct writes the file `facet pack --fit` writes, byte for byte; the correction
    lowers the luminance's error at the nodes; facet.unpack decodes it as the CLI does; wrong
    inputs are refused naming the file."""
    src, fit = materials["rgl_spectral"], materials["fbrdf_spectral"]
    py_out, cli_out = tmp_path / "py.cf.bsdf", tmp_path / "cli.cf.bsdf"
    r = facet.correct(src, fit, py_out, grid=8)
    run_cli("pack", src, "--fit", fit, "--correction", "8", "-o", cli_out)
    assert open(py_out, "rb").read() == open(cli_out, "rb").read()
    assert r["bytes"] == os.path.getsize(py_out) and r["grid"] == 8 and r["bands"] == 8
    assert r["fit_bytes"] == os.path.getsize(fit) and r["incidences"] == 48
    assert r["log_rms_after"] < r["log_rms_before"]
    m = facet.load(py_out)
    assert m.format == "corrected_fit" and "corrected fit" in m.describe()
    plain = tmp_path / "plain.bsdf"
    assert facet.unpack(py_out, plain) == os.path.getsize(plain)
    run_cli("pack", "--unpack", cli_out, "-o", tmp_path / "cli_plain.bsdf")
    assert open(plain, "rb").read() == open(tmp_path / "cli_plain.bsdf", "rb").read()
    wi, wo = random_pairs(2000, seed=17)
    np.testing.assert_array_equal(facet.load(plain).eval(wi, wo), m.eval(wi, wo))
    # Its 8 bands are fewer than the basis it would be held as: the same tables as the plain
    # file's in memory, to the byte; the fit alone holds far less; both are in `facet info`.
    assert m.memory_bytes == facet.load(plain).memory_bytes > facet.load(fit).memory_bytes > 0
    assert "in memory" in m.describe()
    with pytest.raises(facet.Error, match="plastic.binary.*not an RGL"):
        facet.correct(materials["merl"], fit, tmp_path / "x.bsdf")
    with pytest.raises(facet.Error, match="ggx.bsdf.*not an .fbrdf"):
        facet.correct(src, src, tmp_path / "x.bsdf")
    with pytest.raises(facet.Error, match="correction grid of 40"):
        facet.correct(src, fit, tmp_path / "x.bsdf", grid=40)
    assert not os.path.exists(tmp_path / "x.bsdf")
