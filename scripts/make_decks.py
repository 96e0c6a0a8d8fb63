#!/usr/bin/env python3
"""Write the CalculiX/Abaqus decks of the test suite (tests/meshes/*.inp).

    python3 scripts/make_decks.py            # writes tests/meshes/*.inp

- split_cantilever.inp: the split cantilever of prm/target-split-cantilever.prm
  (left box 4.3 x 1 x 1 in 4 x 2 x 2 C3D20, right box 5.7 x 1 x 1 in 4 x 1 x 1
  C3D20, meshed independently and joined by *TIE at x = 4.3), clamped at
  x = 0 (*BOUNDARY on the node set of that face), a tip force of total
  (0, 0, -1) on x = 10 as the consistent nodal loads of a uniform traction
  (*CLOAD), a *STATIC and a *FREQUENCY step; the materials in an *INCLUDE.
- split_cantilever_c3d8.inp / _c3d27.inp: the same with C3D8 / C3D27 elements.
- plate_pressure.inp: a bar 2 x 1 x 1 of C3D8 in two sections sharing the nodes
  of x = 1 (E = 1000, nu = 0.1 and E = 3000, nu = 0.3: the same nu / E, so the
  same lateral strain), symmetry supports (XSYMM, 2, ZSYMM) and a *DLOAD
  pressure -10 on x = 2: uniaxial stress 10, exact u = (0.0133333, -0.001,
  -0.001) at (2, 1, 1).
- stiffened_plate.inp: a plate 10 x 6 x 0.5 (8 x 4 x 1 C3D20R) with a rib
  10 x 0.5 x 2 on top (5 x 1 x 2 C3D20R, a mesh of its own) tied by *TIE with a
  node surface as slave; both ends of both parts held (*BOUNDARY on one node
  set spanning the two bodies), pressure -0.01 on the plate's underside
  (*DLOAD P1), gravity (*DLOAD GRAV on all elements), a *STATIC and a
  *FREQUENCY step (4 modes); lower-case keywords, Fortran exponents and
  *ELSET GENERATE. CalculiX reads it as it is (scripts/compare_calculix.py).
- bad decks: an unknown keyword, a point support, tetrahedra.
"""
import os

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "..", "tests", "meshes")

# Abaqus mid-edge nodes 9-20 (0-based 8-19) on these corner pairs
EDGES = [(0, 1), (1, 2), (2, 3), (3, 0), (4, 5), (5, 6), (6, 7), (7, 4), (0, 4), (1, 5), (2, 6), (3, 7)]
# faces S1..S6 by corners; mid-face nodes 21-26 in this order, 27 the centre
FACES = [(0, 1, 2, 3), (4, 7, 6, 5), (0, 4, 5, 1), (1, 5, 6, 2), (2, 6, 7, 3), (3, 7, 4, 0)]
CORNERS = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)]


class Block:
    """A box [lo, hi] in n[0] x n[1] x n[2] hexahedra of 8, 20 or 27 nodes."""

    def __init__(self, lo, hi, n, nodes_per_element, first_node, first_element):
        self.lo, self.hi, self.n, self.kind = lo, hi, n, nodes_per_element
        self.nodes = {}  # lattice index (2i, 2j, 2k) -> (number, x)
        self.elements = []  # (number, [nodes])
        q = 1 if nodes_per_element == 8 else 2
        number = first_node
        for k in range(q * n[2] + 1):
            for j in range(q * n[1] + 1):
                for i in range(q * n[0] + 1):
                    idx = (i, j, k)
                    if nodes_per_element == 20 and sum(1 for c, m in zip(idx, n) if c % 2 == 1) > 1:
                        continue  # serendipity: no face or centre nodes
                    x = tuple(lo[d] + (hi[d] - lo[d]) * idx[d] / (q * n[d]) for d in range(3))
                    self.nodes[idx] = (number, x)
                    number += 1
        self.next_node = number
        e = first_element
        for k in range(n[2]):
            for j in range(n[1]):
                for i in range(n[0]):
                    base = (q * i, q * j, q * k)
                    corner = [tuple(base[d] + q * c[d] for d in range(3)) for c in CORNERS]
                    ids = [self.nodes[c][0] for c in corner]
                    if nodes_per_element >= 20:
                        for a, b in EDGES:
                            mid = tuple((corner[a][d] + corner[b][d]) // 2 for d in range(3))
                            ids.append(self.nodes[mid][0])
                    if nodes_per_element == 27:
                        for f in FACES:
                            mid = tuple(sum(corner[v][d] for v in f) // 4 for d in range(3))
                            ids.append(self.nodes[mid][0])
                        ids.append(self.nodes[tuple(base[d] + 1 for d in range(3))][0])
                    self.elements.append((e, ids))
                    e += 1
        self.next_element = e

    def nodes_where(self, axis, value):
        return [num for num, x in self.nodes.values() if abs(x[axis] - value) < 1e-12]


def write_nodes(f, blocks):
    f.write("*NODE, NSET=NALL\n")
    for b in blocks:
        for num, x in sorted(b.nodes.values()):
            f.write(f"{num}, {x[0]:.12g}, {x[1]:.12g}, {x[2]:.12g}\n")


def write_elements(f, block, type_, elset):
    f.write(f"*ELEMENT, TYPE={type_}, ELSET={elset}\n")
    for num, ids in block.elements:
        fields = [str(num)] + [str(i) for i in ids]
        # at most 16 entries per line, a trailing comma continues it
        lines = [fields[i:i + 16] for i in range(0, len(fields), 16)]
        f.write(",\n".join(", ".join(l) for l in lines) + "\n")


def write_set(f, keyword, name, ids):
    f.write(f"*{keyword}, {keyword}={name}\n")
    for i in range(0, len(ids), 10):
        f.write(", ".join(str(v) for v in ids[i:i + 10]) + ",\n")


def tip_loads(block, total):
    """Consistent nodal loads of a uniform traction of total `total` on x = hi."""
    x = block.hi[0]
    loads = {}
    q = 1 if block.kind == 8 else 2
    ny, nz = block.n[1], block.n[2]
    area = (block.hi[1] - block.lo[1]) * (block.hi[2] - block.lo[2]) / (ny * nz)
    # weights of one face: bilinear 1/4 each; serendipity corners -1/12,
    # mid-edges 1/3; biquadratic corners 1/36, mid-edges 1/9, centre 4/9
    for j in range(ny):
        for k in range(nz):
            for a in range(q + 1):
                for b in range(q + 1):
                    kind = (a % q != 0) + (b % q != 0) if q == 2 else 0
                    if block.kind == 8:
                        w = 0.25
                    elif block.kind == 20:
                        if kind == 2:
                            continue
                        w = -1.0 / 12 if kind == 0 else 1.0 / 3
                    else:
                        w = [1.0 / 36, 1.0 / 9, 4.0 / 9][kind]
                    idx = (q * block.n[0], q * j + a, q * k + b)
                    num = block.nodes[idx][0]
                    loads[num] = loads.get(num, 0.0) + w * area * total
    return loads


def split_cantilever(kind, name, frequency=True):
    type_ = {8: "C3D8", 20: "C3D20", 27: "C3D27"}[kind]
    left = Block((0, 0, 0), (4.3, 1, 1), (4, 2, 2), kind, 1, 1)
    right = Block((4.3, 0, 0), (10, 1, 1), (4, 1, 1), kind, 1001, 1001)
    with open(os.path.join(OUT, name), "w") as f:
        f.write("*HEADING\nSplit cantilever: two boxes meshed independently, tied at x = 4.3 "
                f"({type_}); written by scripts/make_decks.py\n")
        f.write("** units: any consistent set (E = 1e5, tip force 1)\n")
        write_nodes(f, [left, right])
        write_elements(f, left, type_, "LEFT")
        write_elements(f, right, type_, "RIGHT")
        write_set(f, "NSET", "NFIX", sorted(left.nodes_where(0, 0.0)))
        write_set(f, "NSET", "NTIP", sorted(right.nodes_where(0, 10.0)))
        f.write("*SURFACE, NAME=SLEFT, TYPE=ELEMENT\n")
        for num, ids in left.elements:
            if num % 4 == 0:  # the last element along x: its face S4 (x+) at x = 4.3
                f.write(f"{num}, S4\n")
        f.write("*ELSET, ELSET=RIGHTFIRST, GENERATE\n1001, 1001, 1\n")
        f.write("*SURFACE, NAME=SRIGHT\nRIGHTFIRST, S6\n")
        f.write("*INCLUDE, INPUT=split_cantilever_material.inc\n")
        f.write("*SOLID SECTION, ELSET=LEFT, MATERIAL=STEEL\n*SOLID SECTION, ELSET=RIGHT, MATERIAL=STEEL\n")
        f.write("*TIE, NAME=JOINT, POSITION TOLERANCE=0.01\nSLEFT, SRIGHT\n")
        f.write("*BOUNDARY\nNFIX, 1, 3\n")
        f.write("*STEP\n*STATIC\n*CLOAD\n")
        for num, v in sorted(tip_loads(right, -1.0).items()):
            f.write(f"{num}, 3, {v:.17g}\n")
        f.write("*NODE FILE\nU\n*EL FILE\nS\n*END STEP\n")
        if frequency:
            f.write("*STEP\n*FREQUENCY\n6\n*NODE FILE\nU\n*END STEP\n")
    with open(os.path.join(OUT, "split_cantilever_material.inc"), "w") as f:
        f.write("** the material of the split cantilever decks\n"
                "*MATERIAL, NAME=STEEL\n*ELASTIC\n1e5, 0.3\n*DENSITY\n1e-3\n")


def plate_pressure():
    """Two C3D8 blocks sharing their interface nodes; pressure on x = 2."""
    lo = Block((0, 0, 0), (2, 1, 1), (4, 2, 2), 8, 1, 1)
    with open(os.path.join(OUT, "plate_pressure.inp"), "w") as f:
        f.write("*HEADING\nA bar in uniaxial tension (pressure -10 on x = 2), two materials "
                "sharing nodes at x = 1; written by scripts/make_decks.py\n")
        write_nodes(f, [lo])
        f.write("*ELEMENT, TYPE=C3D8, ELSET=ALL\n")
        a, b = [], []
        for num, ids in lo.elements:
            f.write(f"{num}, " + ", ".join(str(i) for i in ids) + "\n")
        for num, ids in lo.elements:
            (a if (num - 1) % 4 < 2 else b).append(num)
        write_set(f, "ELSET", "SOFT", a)
        write_set(f, "ELSET", "STIFF", b)
        write_set(f, "NSET", "X0", sorted(lo.nodes_where(0, 0.0)))
        write_set(f, "NSET", "Y0", sorted(lo.nodes_where(1, 0.0)))
        write_set(f, "NSET", "Z0", sorted(lo.nodes_where(2, 0.0)))
        ends = [num for num, ids in lo.elements if (num - 1) % 4 == 3]
        write_set(f, "ELSET", "END", ends)
        f.write("*MATERIAL, NAME=SOFTM\n*ELASTIC\n1000, 0.1\n"
                "*MATERIAL, NAME=STIFFM\n*ELASTIC\n3000, 0.3\n")
        f.write("*SOLID SECTION, ELSET=SOFT, MATERIAL=SOFTM\n*SOLID SECTION, ELSET=STIFF, MATERIAL=STIFFM\n")
        f.write("*BOUNDARY\nX0, XSYMM\nY0, 2, 2\nZ0, ZSYMM\n")
        f.write("*STEP\n*STATIC\n*DLOAD\nEND, P4, -10.\n*END STEP\n")


def stiffened_plate():
    plate = Block((0, 0, 0), (10, 6, 0.5), (8, 4, 1), 20, 1, 1)
    rib = Block((0, 2.75, 0.5), (10, 3.25, 2.5), (5, 1, 2), 20, 1001, 1001)
    with open(os.path.join(OUT, "stiffened_plate.inp"), "w") as f:
        f.write("*Heading\nStiffened plate: a rib tied on a plate, non-matching meshes; written by "
                "scripts/make_decks.py\n")
        f.write("*Node, nset=Nall\n")
        for b in (plate, rib):
            for num, x in sorted(b.nodes.values()):
                f.write(f"{num}, {x[0]:.12g}, {x[1]:.12g}, {x[2]:.12g}\n")
        write_elements(f, plate, "C3D20R", "Plate")
        write_elements(f, rib, "C3D20R", "Rib")
        f.write("*Elset, elset=Eall\nPlate, Rib\n")
        ends = sorted(plate.nodes_where(0, 0.0) + plate.nodes_where(0, 10.0) +
                      rib.nodes_where(0, 0.0) + rib.nodes_where(0, 10.0))
        write_set(f, "Nset", "Ends", ends)
        # the rib's underside nodes as a node surface (slave), the plate's top
        # faces under and beside the rib as an element surface (master)
        write_set(f, "Nset", "RibFoot", sorted(rib.nodes_where(2, 0.5)))
        f.write("*Surface, name=SlaveRib, type=NODE\nRibFoot\n")
        f.write("*Elset, elset=PlateMid, generate\n9, 24, 1\n")  # rows j = 1, 2 of 8 x 4
        f.write("*Surface, name=MasterPlate, type=ELEMENT\nPlateMid, S2\n")
        f.write("*Elset, elset=PlateAll, generate\n1, 32\n")
        f.write("*Material, name=Alu\n*Elastic\n7.0D4, 0.33\n*Density\n2.7D-9\n")
        f.write("*Solid Section, elset=Plate, material=Alu\n*Solid Section, elset=Rib, material=Alu\n")
        f.write("*Tie, name=Weld\nSlaveRib, MasterPlate\n")
        f.write("*Boundary\nEnds, 1, 3\n")
        f.write("*Step\n*Static\n*Dload\nPlateAll, P1, -0.01\nEall, GRAV, 9810., 0., 0., -1.\n"
                "*Node print, nset=Nall\nU\n*End step\n")
        f.write("*Step\n*Frequency\n4\n*End step\n")


def bad_decks():
    base = open(os.path.join(OUT, "split_cantilever_c3d8.inp")).read()
    with open(os.path.join(OUT, "bad_unknown_keyword.inp"), "w") as f:
        f.write(base.replace("*BOUNDARY\n", "*ORIENTATION, NAME=OR1\n1., 0., 0., 0., 1., 0.\n*BOUNDARY\n"))
    with open(os.path.join(OUT, "bad_point_support.inp"), "w") as f:
        f.write(base.replace("*BOUNDARY\nNFIX, 1, 3\n", "*BOUNDARY\nNFIX, 1, 3\n1020, 2, 2\n"))
    with open(os.path.join(OUT, "bad_tetrahedra.inp"), "w") as f:
        f.write("*NODE\n1, 0, 0, 0\n2, 1, 0, 0\n3, 0, 1, 0\n4, 0, 0, 1\n"
                "*ELEMENT, TYPE=C3D4, ELSET=E\n1, 1, 2, 3, 4\n")


if __name__ == "__main__":
    split_cantilever(20, "split_cantilever.inp")
    split_cantilever(8, "split_cantilever_c3d8.inp", frequency=False)
    split_cantilever(27, "split_cantilever_c3d27.inp", frequency=False)
    plate_pressure()
    stiffened_plate()
    bad_decks()
