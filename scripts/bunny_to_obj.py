#!/usr/bin/env python3
"""Convert the Stanford bunny of the npm package `bunny` (index.js: exports.positions and
exports.cells) into the Wavefront OBJ shipped in scenes/meshes/bunny.obj: y up, resting on
y = 0, centred on the y axis, 1 unit tall. Run once:
    cd /tmp && npm pack bunny && tar xzf bunny-*.tgz
    python3 scripts/bunny_to_obj.py /tmp/package/index.js scenes/meshes/bunny.obj
Mesh credit: Stanford Computer Graphics Laboratory (Stanford 3D Scanning Repository)."""
import json
import re
import sys


def main(src, dst):
    text = open(src).read()
    def grab(name):
        m = re.search(r"exports\.%s\s*=\s*(\[.*?\]\])" % name, text, re.S)
        if not m:
            sys.exit(f"{src}: no exports.{name}")
        return json.loads(m.group(1))
    pos, cells = grab("positions"), grab("cells")
    lo = [min(p[i] for p in pos) for i in range(3)]
    hi = [max(p[i] for p in pos) for i in range(3)]
    height = hi[1] - lo[1]
    cx, cz = 0.5 * (lo[0] + hi[0]), 0.5 * (lo[2] + hi[2])
    with open(dst, "w") as f:
        f.write("# Stanford bunny (Stanford Computer Graphics Laboratory), from the npm package 'bunny'\n")
        f.write(f"# {len(pos)} vertices, {len(cells)} triangles; y up, base at y = 0, height 1\n")
        for p in pos:
            f.write("v %.6f %.6f %.6f\n" % ((p[0] - cx) / height, (p[1] - lo[1]) / height, (p[2] - cz) / height))
        for c in cells:
            if len(c) != 3:
                sys.exit(f"{src}: a cell with {len(c)} vertices")
            f.write("f %d %d %d\n" % (c[0] + 1, c[1] + 1, c[2] + 1))
    print(f"{dst}: {len(pos)} vertices, {len(cells)} triangles, extent {[h - l for l, h in zip(lo, hi)]}")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit("usage: bunny_to_obj.py index.js out.obj")
    main(sys.argv[1], sys.argv[2])
