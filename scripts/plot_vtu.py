#!/usr/bin/env python3
"""Render meshtie's VTU output with matplotlib only (no ParaView needed).

    python3 scripts/plot_vtu.py RESULTS FIELD OUT.png [--prefix mode --index 7]
        [--warp 0.1] [--view 30,-60] [--categorical] [--title TEXT]

Reads every PREFIX-<body>_INDEX.vtu (or .pvtu, all its pieces) of RESULTS with meshio
(Debian: python3-meshio), keeps the outer faces of the cells (faces that no
other cell of the same body shares), colours them by FIELD (a point field; vector
fields by their magnitude) and draws them with flat shading. --warp moves the
points by that fraction of the largest extent along the displacement (scaled to
its largest magnitude).
"""
import argparse
import glob
import os
import re
import tempfile
import xml.etree.ElementTree as ET

import numpy as np
import matplotlib

try:
    import meshio
except ImportError:
    raise SystemExit("plot_vtu.py reads VTU files with meshio: install it "
                     "(Debian: apt-get install python3-meshio, then run /usr/bin/python3; "
                     "or pip install meshio)")

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402

# the faces of a VTK hexahedron (type 12) by its local vertices
HEX_FACES = [(0, 1, 2, 3), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (3, 0, 4, 7)]


def read_pieces(path):
    """The pieces of one VTU file as meshio meshes: deal.II's parallel writer puts
    one <Piece> per rank into one file, and meshio reads a file's first piece
    only, so each piece is read from a copy of the file that holds it alone."""
    tree = ET.parse(path)
    grid = tree.getroot().find("UnstructuredGrid")
    pieces = grid.findall("Piece")
    if len(pieces) <= 1:
        return [meshio.read(path)]
    meshes = []
    for other in pieces:
        grid.remove(other)
    for piece in pieces:
        grid.append(piece)
        with tempfile.NamedTemporaryFile(suffix=".vtu", delete=False) as f:
            tree.write(f)
        try:
            meshes.append(meshio.read(f.name))
        finally:
            os.remove(f.name)
        grid.remove(piece)
    return meshes


def read_vtu(path):
    """Per piece of one VTU file: the points, the hexahedra (corners first:
    linear, or deal.II's Lagrange cells of VTK type 72) and the point and cell
    fields, read by meshio."""
    out = []
    for mesh in read_pieces(path):
        arrays = {"points": mesh.points}
        hexes = [(i, block) for i, block in enumerate(mesh.cells)
                 if block.type in ("hexahedron", "VTK_LAGRANGE_HEXAHEDRON", "hexahedron27")]
        arrays["hexes"] = (np.concatenate([block.data[:, :8] for _, block in hexes])
                           if hexes else np.zeros((0, 8), dtype=int))
        for name, values in mesh.point_data.items():
            arrays[name] = values
        for name, blocks in mesh.cell_data.items():
            arrays.setdefault(name, np.concatenate([blocks[i] for i, _ in hexes]) if hexes else [])
        out.append(arrays)
    return out


def outer_faces(arrays):
    """Quadrilaterals of the body's boundary: faces of its hexahedra whose points
    (by position: deal.II writes the points of every cell separately) appear once."""
    pts, hexes = arrays["points"], arrays["hexes"]
    key = np.round(pts / (np.abs(pts).max() + 1e-300) * 1e9).astype(np.int64)
    _, ids = np.unique(key, axis=0, return_inverse=True)
    faces = np.concatenate([hexes[:, list(f)] for f in HEX_FACES])
    cells = np.tile(np.arange(len(hexes)), len(HEX_FACES))
    sig = np.sort(ids.reshape(-1)[faces], axis=1)
    _, inv, count = np.unique(sig, axis=0, return_inverse=True, return_counts=True)
    outer = count[inv.reshape(-1)] == 1
    return faces[outer], cells[outer]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("directory")
    ap.add_argument("field")
    ap.add_argument("png")
    ap.add_argument("--prefix", default="static")
    ap.add_argument("--index", type=int, default=0)
    ap.add_argument("--warp", type=float, default=0.0)
    ap.add_argument("--view", default="25,-55", help="elevation,azimuth in degrees")
    ap.add_argument("--categorical", action="store_true", help="contact_status: tied / untied / other")
    ap.add_argument("--title", default="", help="default: the field and, for modes, the frequency (TIME)")
    ap.add_argument("--hide", default="", help="regular expression: bodies not drawn (e.g. 'panel')")
    ap.add_argument("--explode", type=float, default=0.0,
                    help="move every body away from the assembly's centre by this fraction of "
                         "its centre's distance (opens the joints)")
    a = ap.parse_args()

    polys, values = [], []
    # one .vtu per body and step (meshtie's default), or a .pvtu record of pieces
    found = sorted(glob.glob(os.path.join(a.directory, "%s-*_%02d.vtu" % (a.prefix, a.index))) +
                   glob.glob(os.path.join(a.directory, "%s-*_%02d.pvtu" % (a.prefix, a.index))))
    for record in found:
        body = re.sub(r"_\d+\.p?vtu$", "", os.path.basename(record))[len(a.prefix) + 1:]
        if a.hide and re.search(a.hide, body):
            continue
        if record.endswith(".pvtu"):
            with open(record) as f:
                pieces = re.findall(r'Piece Source="([^"]+)"', f.read())
        else:
            pieces = [os.path.basename(record)]
        for arr in [arr for piece in pieces for arr in read_vtu(os.path.join(a.directory, piece))]:
            if len(arr["hexes"]) == 0:
                continue
            pts = arr["points"].astype(float)
            if a.warp and "displacement" in arr:
                u = arr["displacement"].astype(float)
                pts = pts + u  # scaled below, once all bodies are read
                arr["_u"] = u
            faces, cells = outer_faces(arr)
            # a body without the field (a master only has no contact_status) shows 0
            f = arr[a.field].astype(float) if a.field in arr else np.zeros(len(arr["points"]))
            if f.ndim > 1:
                f = np.linalg.norm(f, axis=1)
            polys.append([arr["points"].astype(float), arr.get("_u"), faces, body])
            # cell data (one value per cell: contact_status) or point data
            n_cells = len(arr["hexes"])
            values.append(f[cells] if len(f) == n_cells and len(f) != len(arr["points"])
                          else f[faces].mean(axis=1))
    if not polys:
        raise SystemExit("no %s-*_%02d.vtu or .pvtu in %s" % (a.prefix, a.index, a.directory))
    allpts = np.concatenate([p[0] for p in polys])
    if a.explode:
        centre = (allpts.max(axis=0) + allpts.min(axis=0)) / 2
        bodies = {}
        for p in polys:
            bodies.setdefault(p[3], []).append(p[0])
        shift = {b: a.explode * (np.concatenate(x).mean(axis=0) - centre) for b, x in bodies.items()}
        for p in polys:
            p[0] = p[0] + shift[p[3]]
    extent = (allpts.max(axis=0) - allpts.min(axis=0)).max()
    umax = max((np.linalg.norm(p[1], axis=1).max() if p[1] is not None else 0) for p in polys)
    scale = a.warp * extent / umax if a.warp and umax > 0 else 0.0
    quads = np.concatenate([(p[0] + (scale * p[1] if p[1] is not None else 0))[p[2]] for p in polys])
    vals = np.concatenate(values)

    fig = plt.figure(figsize=(9, 7))
    ax = fig.add_subplot(projection="3d")
    if a.categorical:
        # contact_status (cell data): 1 a cell with tied slave nodes, -1 one
        # with an untied contact node, 0 elsewhere
        colours = np.array([[0.8, 0.8, 0.8, 1], [0.85, 0.1, 0.1, 1], [0.1, 0.6, 0.1, 1]])
        c = colours[np.where(vals > 0.5, 2, np.where(vals < -0.5, 1, 0))]
    else:
        norm = plt.Normalize(vals.min(), vals.max())
        c = plt.cm.viridis(norm(vals))
    # flat shading by the face normal against a fixed light
    n = np.cross(quads[:, 2] - quads[:, 0], quads[:, 3] - quads[:, 1])
    n /= np.linalg.norm(n, axis=1)[:, None] + 1e-300
    light = np.array([0.4, -0.5, 0.77])
    shade = 0.55 + 0.45 * np.abs(n @ light)
    c = c.copy()
    c[:, :3] *= shade[:, None]
    ax.add_collection3d(Poly3DCollection(quads, facecolors=c, edgecolors=(0, 0, 0, 0.15), linewidths=0.2))
    lo, hi = quads.reshape(-1, 3).min(axis=0), quads.reshape(-1, 3).max(axis=0)
    mid, half = (lo + hi) / 2, (hi - lo).max() / 2
    ax.set_xlim(mid[0] - half, mid[0] + half)
    ax.set_ylim(mid[1] - half, mid[1] + half)
    ax.set_zlim(mid[2] - half, mid[2] + half)
    elev, azim = (float(v) for v in a.view.split(","))
    ax.view_init(elev, azim)
    ax.set_axis_off()
    if a.categorical:
        from matplotlib.patches import Patch
        ax.legend(handles=[Patch(color=colours[2], label="slave cell, tied"),
                           Patch(color=colours[1], label="contact node left untied"),
                           Patch(color=colours[0], label="other cells (masters included)")],
                  loc="lower left")
    else:
        sm = plt.cm.ScalarMappable(cmap="viridis", norm=norm)
        fig.colorbar(sm, ax=ax, shrink=0.6, label=a.field)
    ax.set_title(a.title or "%s (%s %d)" % (a.field, a.prefix, a.index))
    fig.tight_layout()
    fig.savefig(a.png, dpi=110)
    print("wrote", a.png, "(%d faces)" % len(quads))


if __name__ == "__main__":
    main()
