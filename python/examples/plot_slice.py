#!/usr/bin/env python3
"""Plot a slice of a measured material and of its compressed fit, side by side.

    PYTHONPATH=build/python python3 python/examples/plot_slice.py MEASURED COMPRESSED [-o slice.png]

MEASURED and COMPRESSED are any files facet reads (.bsdf, .binary, .fbrdf). For three angles of
incidence in the x-z plane, fr*cos(theta_o) of both along the plane of incidence (theta_o from
-89 to 89 degrees, negative on the side of wi), at one wavelength (550 nm; RGB data are upsampled to
spectra as facet renders them), on a log scale; and the relative difference below.
"""

import argparse

import matplotlib.pyplot as plt
import numpy as np

import facet


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("measured")
    ap.add_argument("compressed")
    ap.add_argument("-o", "--output", default="slice.png")
    ap.add_argument("--lambda", dest="lam", type=float, default=550.0, help="wavelength (nm)")
    args = ap.parse_args()

    a, b = facet.load(args.measured), facet.load(args.compressed)
    theta_o = np.radians(np.linspace(-89, 89, 713))
    wo = np.stack([np.sin(theta_o), np.zeros_like(theta_o), np.cos(theta_o)], 1)
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(7, 6), sharex=True, height_ratios=[3, 1])
    for theta_i, colour in zip((0.0, 45.0, 75.0), ("tab:blue", "tab:green", "tab:red")):
        t = np.radians(theta_i)
        wi = np.tile([-np.sin(t), 0.0, np.cos(t)], (len(theta_o), 1))  # wi on the negative-x side
        fa = a.eval(wi, wo, wavelengths=[args.lam])[:, 0] * wo[:, 2]
        fb = b.eval(wi, wo, wavelengths=[args.lam])[:, 0] * wo[:, 2]
        deg = np.degrees(theta_o)
        top.semilogy(deg, np.maximum(fa, 1e-6), color=colour, label="measured, θi = %g°" % theta_i)
        top.semilogy(deg, np.maximum(fb, 1e-6), color=colour, ls="--", label="compressed, θi = %g°" % theta_i)
        bottom.plot(deg, (fb - fa) / np.maximum(fa, 1e-3 * fa.max()), color=colour)
    top.set_ylabel("fr · cos θo at %g nm" % args.lam)
    top.set_title("%s\nagainst %s" % (a.path, b.path), fontsize=8)
    top.legend(fontsize=7, ncol=3)
    bottom.set_ylabel("relative difference")
    bottom.set_xlabel("θo in the plane of incidence (degrees; negative: the side of wi)")
    bottom.axhline(0, color="grey", lw=0.5)
    fig.tight_layout()
    fig.savefig(args.output, dpi=110)
    print("wrote", args.output)


if __name__ == "__main__":
    main()
