#!/usr/bin/env python3
"""The interface traction across a tied joint, node-to-face against dual mortar.

Runs meshtie on the paper's 4.1 cube assembly (prm/paper-4.1-cube-assembly.prm:
a 3^3-cell p = 3 cube clamped at x = 0, tied at x = 1 to a 2^3-cell p = 4 cube
loaded in shear at its far end) once per tie method, reads the interface
traction table meshtie writes (static-interface-traction-00.csv: the slave
residual per unit of tied area, lambda = D^-1 r, and sigma n from the stresses
on both sides) and draws, per method, the normal traction on the slave face
and, along the line y = 0.5 of the joint, lambda . n against sigma n of the two
sides and the beam-theory bending stress 12 M (z - 1/2) (M = 1 at x = 1).
Prints the misfit figures; never fails on time.

    python3 scripts/plot_interface_traction.py [--meshtie build/meshtie]
        [--gap 0.005] [--plot doc/interface-traction.png]
"""
import argparse, csv, os, subprocess, tempfile

from meshtie_run import DEFAULT_MESHTIE, ENV

here = os.path.dirname(os.path.abspath(__file__))


def run(meshtie, method, gap, folder):
    src = open(os.path.join(here, "..", "prm", "paper-4.1-cube-assembly.prm")).read()
    src = src.replace("set Shift = 0.005, 0, 0", f"set Shift = {gap}, 0, 0")
    src = src.replace("set Directory    = output-paper-4.1", f"set Directory = {folder}")
    src += f"\nsubsection Contact\n  set Tie method = {method}\nend\n"
    prm = os.path.join(folder, "scene.prm")
    with open(prm, "w") as f:
        f.write(src)
    r = subprocess.run([meshtie, prm], env=ENV, capture_output=True, text=True)
    if r.returncode != 0:
        raise SystemExit(f"meshtie failed ({method}):\n{r.stdout}\n{r.stderr}")
    rows = list(csv.DictReader(open(os.path.join(folder, "static-interface-traction-00.csv"))))
    lines = [l for l in r.stdout.splitlines() if "interface" in l]
    return rows, lines


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--meshtie", default=DEFAULT_MESHTIE)
    ap.add_argument("--gap", type=float, default=0.005)
    ap.add_argument("--plot", default=None)
    a = ap.parse_args()
    data = {}
    for method in ("node-to-face", "mortar"):
        with tempfile.TemporaryDirectory() as tmp:
            rows, lines = run(a.meshtie, method, a.gap, tmp)
        data[method] = rows
        print(f"{method}:")
        for l in lines:
            print("  " + l)
    if not a.plot:
        return
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    f = lambda r, k: float(r[k])
    def normal(r, prefix):
        return sum(f(r, prefix + "_" + c) * f(r, "n_" + c) for c in "xyz")
    def misfit(r):
        return sum((f(r, "traction_" + c) - f(r, "slave_sigma_n_" + c)) ** 2 for c in "xyz") ** 0.5
    fig, ax = plt.subplots(1, 4, figsize=(20, 4.6))
    rows = data["mortar"]
    vmax = max(abs(normal(r, "traction")) for r in rows)
    def face_map(axis, rows, values, title, **kw):
        sc = axis.scatter([f(r, "y") for r in rows], [f(r, "z") for r in rows], c=values,
                          s=60, edgecolors="k", linewidths=0.3, **kw)
        axis.set_title(title, fontsize=10)
        axis.set_xlabel("y")
        axis.set_ylabel("z")
        axis.set_aspect("equal")
        fig.colorbar(sc, ax=axis, shrink=0.85)
    face_map(ax[0], rows, [normal(r, "traction") for r in rows],
             "mortar: normal traction $\\lambda\\cdot n$ on the slave face",
             cmap="coolwarm", vmin=-vmax, vmax=vmax)
    scale = max(max(abs(normal(r, "traction")) for r in rows) for rows in data.values())
    mmax = max(misfit(r) for rows in data.values() for r in rows) / scale
    for i, method in enumerate(("node-to-face", "mortar")):
        rows = data[method]
        face_map(ax[1 + i], rows, [misfit(r) / scale for r in rows],
                 f"{method}: $|\\lambda - \\sigma_s n|$ / max $|\\lambda|$", cmap="viridis",
                 vmin=0, vmax=mmax)
    line = ax[3]
    styles = {"node-to-face": ("tab:red", "o"), "mortar": ("tab:blue", "s")}
    for method, rows in data.items():
        y0 = min((f(r, "y") for r in rows), key=lambda y: abs(y - 0.5))
        col = sorted((r for r in rows if abs(f(r, "y") - y0) < 1e-9), key=lambda r: f(r, "z"))
        z = [f(r, "z") for r in col]
        color, marker = styles[method]
        line.plot(z, [normal(r, "traction") for r in col], marker=marker, color=color, ls="-",
                  label=f"{method}: $\\lambda\\cdot n$ (D$^{{-1}}$ r)")
        line.plot(z, [normal(r, "slave_sigma_n") for r in col], color=color, ls=":",
                  label=f"{method}: slave $\\sigma n\\cdot n$")
        line.plot(z, [normal(r, "master_sigma_n") for r in col], color=color, ls="--",
                  label=f"{method}: master $\\sigma n\\cdot n$")
    zz = [i / 50 for i in range(51)]
    line.plot(zz, [12 * (t - 0.5) for t in zz], color="k", lw=0.8, label="beam theory")
    line.set_xlabel("z (joint x = 1)")
    line.set_ylabel("normal traction")
    line.set_title("across the joint, slave nodes nearest y = 0.5")
    line.legend(fontsize=7)
    line.grid(alpha=0.3)
    fig.suptitle(f"Paper 4.1 cube assembly (gap {a.gap}): interface traction of the tie")
    fig.tight_layout()
    fig.savefig(a.plot, dpi=120)
    print("wrote", a.plot)


if __name__ == "__main__":
    main()
