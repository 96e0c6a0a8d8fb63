#!/usr/bin/env python3
"""Writes the faulty gmsh meshes of tests/bad_input (format 2.2, hexahedra, physical
volume 1, physical surface 1 on z = 0 so that a support can be given):
  tangled_cube.msh      2x2x2 unit cube whose centre node is moved above the top face
  duplicate_nodes.msh   two unit cubes side by side whose shared face has its own nodes
                        in each cube (coincident, not shared)
  two_pieces.msh        two unit cubes 0.5 apart in one volume
  two_pieces_one_held.msh  the same, with the surface z = 0 (physical 1) on the first only
Run from this folder: python3 make_bad_meshes.py"""


def write(name, nodes, hexes, quads):
    with open(name, "w") as f:
        f.write("$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n%d\n" % len(nodes))
        for i, p in enumerate(nodes):
            f.write("%d %.17g %.17g %.17g\n" % ((i + 1,) + tuple(p)))
        f.write("$EndNodes\n$Elements\n%d\n" % (len(hexes) + len(quads)))
        k = 1
        for q in quads:
            f.write("%d 3 2 1 1 %s\n" % (k, " ".join(str(v + 1) for v in q)))
            k += 1
        for h in hexes:
            f.write("%d 5 2 1 1 %s\n" % (k, " ".join(str(v + 1) for v in h)))
            k += 1
        f.write("$EndElements\n")


def block(n, origin, size, nodes, hexes, quads):
    """n^3 cells; returns nothing, appends (gmsh node order: bottom face, then top)."""
    base = len(nodes)
    idx = lambda i, j, k: base + i + (n + 1) * (j + (n + 1) * k)
    for k in range(n + 1):
        for j in range(n + 1):
            for i in range(n + 1):
                nodes.append([origin[0] + size * i / n, origin[1] + size * j / n,
                              origin[2] + size * k / n])
    for k in range(n):
        for j in range(n):
            for i in range(n):
                hexes.append([idx(i, j, k), idx(i + 1, j, k), idx(i + 1, j + 1, k), idx(i, j + 1, k),
                              idx(i, j, k + 1), idx(i + 1, j, k + 1), idx(i + 1, j + 1, k + 1),
                              idx(i, j + 1, k + 1)])
                if k == 0:
                    quads.append([idx(i, j, 0), idx(i, j + 1, 0), idx(i + 1, j + 1, 0), idx(i + 1, j, 0)])


nodes, hexes, quads = [], [], []
block(2, (0, 0, 0), 1.0, nodes, hexes, quads)
nodes[1 + 3 * (1 + 3 * 1)] = [0.5, 0.5, 1.4]
write("tangled_cube.msh", nodes, hexes, quads)

nodes, hexes, quads = [], [], []
block(1, (0, 0, 0), 1.0, nodes, hexes, quads)
block(1, (1, 0, 0), 1.0, nodes, hexes, quads)
write("duplicate_nodes.msh", nodes, hexes, quads)

nodes, hexes, quads = [], [], []
block(1, (0, 0, 0), 1.0, nodes, hexes, quads)
block(1, (1.5, 0, 0), 1.0, nodes, hexes, quads)
write("two_pieces.msh", nodes, hexes, quads)

nodes, hexes, quads = [], [], []
block(1, (0, 0, 0), 1.0, nodes, hexes, quads)
q = list(quads)
block(1, (1.5, 0, 0), 1.0, nodes, hexes, quads)
write("two_pieces_one_held.msh", nodes, hexes, q)
