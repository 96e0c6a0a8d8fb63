#!/usr/bin/env python3
"""Writes the two-part gmsh assemblies of tests/static and tests/bad_input (format 2.2,
hexahedra). A base plate [0, 2] x [0, 1] x [0, 0.5] (4 x 2 x 1 cells, physical volume 1
"base") carries a post [0.5, 1.5] x [0, 1] x [0.5, 1.5] (physical volume 2 "post");
physical surface 1 "bottom" is z = 0 of the base, 2 "top" is z = 1.5 of the post.
  assembly_two_volumes.msh  post of 3 x 3 x 3 cells, its own nodes (non-matching joint)
  assembly_base.msh, assembly_post.msh  the same two parts, one file each
  assembly_conformal.msh    post of 2 x 2 x 2 cells sharing the base's nodes on the joint
Run from this folder: python3 make_assembly_meshes.py"""

BASE = ((0, 0, 0), (2, 1, 0.5), (4, 2, 1))


def box(lo, hi, n):
    """Nodes and hexahedra (gmsh order) of a box with n cells per direction."""
    nodes, hexes = [], []
    idx = lambda i, j, k: i + (n[0] + 1) * (j + (n[1] + 1) * k)
    for k in range(n[2] + 1):
        for j in range(n[1] + 1):
            for i in range(n[0] + 1):
                nodes.append(tuple(lo[d] + (hi[d] - lo[d]) * (i, j, k)[d] / n[d] for d in range(3)))
    for k in range(n[2]):
        for j in range(n[1]):
            for i in range(n[0]):
                hexes.append([idx(i, j, k), idx(i + 1, j, k), idx(i + 1, j + 1, k), idx(i, j + 1, k),
                              idx(i, j, k + 1), idx(i + 1, j, k + 1), idx(i + 1, j + 1, k + 1),
                              idx(i, j + 1, k + 1)])
    return nodes, hexes


def write(name, parts, shared):
    """parts: (volume tag, lo, hi, n, [(surface tag, axis, value)]); shared: merge
    coincident nodes of different parts (a conformal assembly)."""
    nodes, key, elements = [], {}, []
    for tag, lo, hi, n, surfaces in parts:
        pn, ph = box(lo, hi, n)
        local = []
        for p in pn:
            k = tuple(round(c, 12) for c in p) + (() if shared else (tag,))
            if k not in key:
                key[k] = len(nodes)
                nodes.append(p)
            local.append(key[k])
        for h in ph:
            elements.append((5, tag, [local[v] for v in h]))
            for stag, axis, value in surfaces:
                # faces of this hexahedron on the plane (gmsh quad order)
                for f in ([0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [3, 7, 6, 2], [0, 4, 7, 3],
                          [1, 2, 6, 5]):
                    if all(abs(pn[h[v]][axis] - value) < 1e-12 for v in f):
                        elements.append((3, stag, [local[h[v]] for v in f]))
    with open(name, "w") as f:
        f.write("$MeshFormat\n2.2 0 8\n$EndMeshFormat\n")
        names = [(2, 1, "bottom"), (2, 2, "top"), (3, 1, "base"), (3, 2, "post")]
        f.write("$PhysicalNames\n%d\n" % len(names))
        for d, t, n in names:
            f.write('%d %d "%s"\n' % (d, t, n))
        f.write("$EndPhysicalNames\n$Nodes\n%d\n" % len(nodes))
        for i, p in enumerate(nodes):
            f.write("%d %.17g %.17g %.17g\n" % ((i + 1,) + tuple(p)))
        f.write("$EndNodes\n$Elements\n%d\n" % len(elements))
        # surfaces first, then volumes (as gmsh writes them)
        elements.sort(key=lambda e: e[0] == 5)
        for k, (typ, tag, vs) in enumerate(elements):
            f.write("%d %d 2 %d %d %s\n" % (k + 1, typ, tag, tag, " ".join(str(v + 1) for v in vs)))
        f.write("$EndElements\n")


base = (1, BASE[0], BASE[1], BASE[2], [(1, 2, 0.0)])
post = (2, (0.5, 0, 0.5), (1.5, 1, 1.5), (3, 3, 3), [(2, 2, 1.5)])
write("assembly_two_volumes.msh", [base, post], False)
write("assembly_base.msh", [base], False)
write("assembly_post.msh", [post], False)
write("assembly_conformal.msh", [base, (2, (0.5, 0, 0.5), (1.5, 1, 1.5), (2, 2, 2), [(2, 2, 1.5)])], True)
