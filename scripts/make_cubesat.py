#!/usr/bin/env python3
"""Write the CubeSat-like assembly of the paper's section 4.5 as a gmsh .geo file
and the meshtie decks that analyse it.

    python3 scripts/make_cubesat.py            # writes prm/cubesat.geo, prm/cubesat-*.prm
    gmsh -3 -setnumber h 5 prm/cubesat.geo -o prm/cubesat.msh

A 1U frame in mm-t-s units (aluminium, E = 70000 MPa, rho = 2.7e-9 t/mm^3), 24 parts:
four corner rails, eight frame bars (top and bottom), four side panels, a base plate,
four standoffs, an inner board on the standoffs, and two L brackets that hold the
board to the side panels. Every part is meshed on its own (structured hexahedra of
about h mm) and parts touch across gaps of 0.01 mm (1e-4 of the 100 mm frame), so
every joint is non-matching; each L bracket is three blocks meshed conformally (shared
nodes) inside one physical volume, so it is one body. Each part is a physical volume
named like the body that reads it; the base plate's bottom face is the physical
surface "base".
"""
import argparse
import os

GAP = 0.01
# lowest elastic frequency (Hz) of the test decks (p = 1, h = 10 mm), measured
test_f7 = "1659.8"


class Geo:
    def __init__(self):
        self.lines = []
        self.n = 0

    def var(self):
        self.n += 1
        return "o%d" % self.n

    def box(self, lo, hi):
        """A structured hexahedral box; returns (volume expression, bottom surface)."""
        dx, dy, dz = (hi[i] - lo[i] for i in range(3))
        p, l, s, v = self.var(), self.var(), self.var(), self.var()
        self.lines += [
            "%s = newp; Point(%s) = {%.6g, %.6g, %.6g};" % (p, p, *lo),
            "%s[] = Extrude {%.6g, 0, 0} {Point{%s}; Layers{Ceil(%.6g / h)};};" % (l, dx, p, dx),
            "%s[] = Extrude {0, %.6g, 0} {Line{%s[1]}; Layers{Ceil(%.6g / h)}; Recombine;};"
            % (s, dy, l, dy),
            "%s[] = Extrude {0, 0, %.6g} {Surface{%s[1]}; Layers{Ceil(%.6g / h)}; Recombine;};"
            % (v, dz, s, dz),
        ]
        return ["%s[1]" % v], "%s[1]" % s

    def l_bracket(self, x0, x_web, x_end, y0, y1, z0, z_corner, z_top):
        """An L of three conformal blocks in the x-z plane, extruded in y: a web
        x0..x_web from z0 to z_top, a flange x_web..x_end from z_corner to z_top
        (x_end < x0 mirrors it)."""
        p, a, b, c, d, v = (self.var() for _ in range(6))
        sx = 1 if x_end > x0 else -1
        self.lines += [
            "%s = newp; Point(%s) = {%.6g, %.6g, %.6g};" % (p, p, x0, y0, z0),
            # bottom edge of the web, then the web below the corner, the corner
            "%s[] = Extrude {%.6g, 0, 0} {Point{%s}; Layers{Ceil(%.6g / h)};};"
            % (a, x_web - x0, p, abs(x_web - x0)),
            "%s[] = Extrude {0, 0, %.6g} {Line{%s[1]}; Layers{Ceil(%.6g / h)}; Recombine;};"
            % (b, z_corner - z0, a, z_corner - z0),
            "%s[] = Extrude {0, 0, %.6g} {Line{%s[0]}; Layers{Ceil(%.6g / h)}; Recombine;};"
            % (c, z_top - z_corner, b, z_top - z_corner),
            # the flange from the corner block's outer side: the lateral line that
            # gmsh makes from the start point of the extruded top line (x = x_web)
            "%s[] = Extrude {%.6g, 0, 0} {Line{%s[2]}; Layers{Ceil(%.6g / h)}; Recombine;};"
            % (d, x_end - x_web, c, abs(x_end - x_web)),
            "%s[] = Extrude {0, %.6g, 0} {Surface{%s[1], %s[1], %s[1]}; Layers{Ceil(%.6g / h)}; Recombine;};"
            % (v, y1 - y0, b, c, d, y1 - y0),
        ]
        del sx
        return ["%s[1]" % v, "%s[7]" % v, "%s[13]" % v]


def build(geo):
    g = GAP
    parts = {}  # name -> volume expressions
    base = None
    W, R, H, T = 100.0, 8.5, 113.5, 1.5  # width, rail size, height, panel thickness
    corners = {"rail_1": (0, 0), "rail_2": (W - R, 0), "rail_3": (W - R, W - R), "rail_4": (0, W - R)}
    for name, (x, y) in corners.items():
        parts[name], _ = geo.box((x, y, 0), (x + R, y + R, H))
    for level, z in (("bottom", 0.0), ("top", H - R)):
        parts["bar_%s_y0" % level], _ = geo.box((R + g, 0, z), (W - R - g, R, z + R))
        parts["bar_%s_y1" % level], _ = geo.box((R + g, W - R, z), (W - R - g, W, z + R))
        parts["bar_%s_x0" % level], _ = geo.box((0, R + g, z), (R, W - R - g, z + R))
        parts["bar_%s_x1" % level], _ = geo.box((W - R, R + g, z), (W, W - R - g, z + R))
    parts["panel_y0"], _ = geo.box((0, -T - g, 0), (W, -g, H))
    parts["panel_y1"], _ = geo.box((0, W + g, 0), (W, W + T + g, H))
    parts["panel_x0"], _ = geo.box((-T - g, 0, 0), (-g, W, H))
    parts["panel_x1"], _ = geo.box((W + g, 0, 0), (W + T + g, W, H))
    parts["base_plate"], base = geo.box((0, 0, -2 - g), (W, W, -g))
    z_board = 48.0
    for i, (cx, cy) in enumerate(((25, 25), (75, 25), (75, 75), (25, 75))):
        parts["standoff_%d" % (i + 1)], _ = geo.box((cx - 2.5, cy - 2.5, 0), (cx + 2.5, cy + 2.5, z_board))
    t_board = 1.6
    parts["board"], _ = geo.box((10, 10, z_board + g), (W - 10, W - 10, z_board + g + t_board))
    top = z_board + 2 * g + t_board
    parts["bracket_x0"] = geo.l_bracket(0, 2, 15, 40, 60, 38, top, top + 2)
    parts["bracket_x1"] = geo.l_bracket(W, W - 2, W - 15, 40, 60, 38, top, top + 2)
    return parts, base


def write_geo(path, parts, base, geo):
    with open(path, "w") as f:
        f.write("// CubeSat-like assembly (paper section 4.5), written by scripts/make_cubesat.py.\n")
        f.write("// Mesh: gmsh -3 -setnumber h 5 cubesat.geo -o cubesat.msh (h: cell size in mm)\n")
        f.write("If (!Exists(h))\n  h = 5;\nEndIf\n")
        f.write("\n".join(geo.lines) + "\n")
        for name, vols in parts.items():
            f.write('Physical Volume("%s") = {%s};\n' % (name, ", ".join(vols)))
        f.write('Physical Surface("base") = {%s};\n' % base)


def write_prm(path, parts, analysis, degree, mesh, test=""):
    names = list(parts)
    with open(path, "w") as f:
        f.write("# CubeSat-like assembly (paper 4.5), written by scripts/make_cubesat.py: %d parts\n"
                % len(names))
        f.write("# from one gmsh file (each physical volume is a body: 'Bodies from file'), tied\n"
                "# automatically across 0.01 mm gaps; mm-t-s units.\n")
        f.write(test)
        f.write("set Analysis         = %s\n" % analysis)
        f.write("set Bodies from file = %s\n" % mesh)
        f.write("set Materials        = aluminium\n")
        f.write("subsection Material aluminium\n  set Young's modulus = 70000\n"
                "  set Poisson's ratio = 0.33\n  set Density         = 2.7e-9\nend\n")
        f.write("subsection Body defaults\n  set Polynomial degree = %d\nend\n" % degree)
        if analysis == "static":
            f.write("subsection Body base_plate\n  set Boundary conditions = clamp\n"
                    "  subsection Boundary condition clamp\n    set Type         = fixed\n"
                    "    set Boundary ids = base\n  end\nend\n")
            # 10 g launch load along the axis, in mm/s^2
            f.write("subsection Loads\n  set Gravity = 0, 0, -98100\nend\n")
            # thin panels one cell thick: |K||u| is 1e5 |f|, so 1e-10 is at the
            # round-off floor; 1e-8 is far below what an engineer reads
            if not test:
                f.write("subsection Solver\n  set Tolerance = 1e-8\nend\n")
        else:
            f.write("subsection Modal analysis\n  set Number of modes = 12\nend\n")
        if test and analysis == "modal":
            # six rigid modes first, then the lowest elastic one of this mesh
            f.write("subsection Verification\n  set Reference frequencies = 0, 0, 0, 0, 0, 0, %s\n"
                    "  set Frequency tolerance   = 1e-4\nend\n" % test_f7)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=os.path.join(os.path.dirname(__file__), "..", "prm"))
    ap.add_argument("--degree", type=int, default=2)
    ap.add_argument("--tests", default="", help="also write the test decks (p = 1) under this tests/ directory")
    args = ap.parse_args()
    geo = Geo()
    parts, base = build(geo)
    write_geo(os.path.join(args.out, "cubesat.geo"), parts, base, geo)
    write_prm(os.path.join(args.out, "cubesat-modes.prm"), parts, "modal", args.degree, "prm/cubesat.msh")
    write_prm(os.path.join(args.out, "cubesat-static.prm"), parts, "static", args.degree, "prm/cubesat.msh")
    if args.tests:
        note = ("# The test of the 24-part model: p = 1 on prm/cubesat.msh (h = 10 mm); the\n"
                "# decks are written by scripts/make_cubesat.py --tests tests.\nset Test mode = true\n")
        mesh = "@SOURCE_DIR@/../../prm/cubesat.msh"
        write_prm(os.path.join(args.tests, "modes", "cubesat_free.prm.in"), parts, "modal", 1, mesh, note)
        # (the static test pins the 84 interface forces to 7 digits, components
        # of 1e-7 of the loads included: a relative residual of 1e-10 resolves
        # them, the automatic tolerance's energy target 1e-9 does not)
        solver = ("subsection Solver\n"
                  "  # the interface forces to 7 digits, their components of 1e-7 of the\n"
                  "  # loads included (the automatic tolerance: 7e-5 of such a component)\n"
                  "  set Tolerance = 1e-10\n"
                  "end\n")
        write_prm(os.path.join(args.tests, "static", "cubesat_gravity.prm.in"), parts, "static", 1,
                  mesh, note)
        with open(os.path.join(args.tests, "static", "cubesat_gravity.prm.in"), "a") as f:
            f.write(solver)
    print("%d parts; wrote cubesat.geo, cubesat-modes.prm, cubesat-static.prm in %s" % (len(parts), args.out))


if __name__ == "__main__":
    main()
