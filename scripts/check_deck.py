#!/usr/bin/env python3
"""CalculiX/Abaqus decks run as `meshtie deck.inp` (ctest unit/abaqus_deck).

Runs meshtie (the executable given as the first argument) on the split-
cantilever deck of tests/meshes (scripts/make_decks.py: two C3D20 boxes tied
by *TIE, *BOUNDARY on a node set, consistent *CLOAD nodal loads, a *STATIC and
a *FREQUENCY step, the material in an *INCLUDE) and checks:

1. `meshtie deck.inp` from another working directory: exit 0, the output
   folder <deck>-results holds deck.prm, deck.msh and summary.json; the strain
   energy and the six frequencies are those of the equivalent parameter file
   (tests/static/deck_split_cantilever_equivalent.prm) to 1e-7;
2. the translation kept in the folder, `meshtie <folder>/deck.prm`, gives the
   same figures (the user can edit and rerun it);
3. `mpirun -np 2 meshtie deck.inp`: the same figures;
4. `meshtie --validate deck.inp` and `--dry-run` exit 0;
5. `--set "Body defaults/Polynomial degree=3"` raises every body above the
   deck's element order: the bodies report p = 3 and the energy rises toward
   the converged value;
6. spellings that mean the same deck give the same answer: ENCASTRE for
   dofs 1-3, the dofs in two lines, a keyword line continued after a comma;
7. broken decks are refused with exit status 1 and one message naming the
   file and line: a missing *INCLUDE file, an element naming an undefined
   node, a *TIE naming an undefined surface, a C3D8 element with 7 nodes.

Prints what it checked; exits non-zero on the first failed check.
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
MESHES = os.path.join(HERE, "..", "tests", "meshes")
ENERGY = 0.019863121513139615
FREQUENCIES = [16.1807802904394, 16.180780290489366, 97.23065430511477, 97.23065430511883,
               146.86075316252527, 251.1537189002043]

ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
           OMPI_MCA_mpi_yield_when_idle="1")


def fail(message):
    print("FAILED: " + message)
    sys.exit(1)


def run(command, cwd, expect=0):
    r = subprocess.run(command, cwd=cwd, env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                       text=True, timeout=600)
    if r.returncode != expect:
        fail(f"{' '.join(command)} exited with {r.returncode}, expected {expect}:\n"
             f"{r.stdout[-3000:]}\n{r.stderr[-3000:]}")
    return r


def figures(folder):
    s = json.load(open(os.path.join(folder, "summary.json")))
    c = s["cycles"][0]
    return c["results"]["strain_energy"], [m["frequency_hz"] for m in c["modes"]]


def same(folder, what):
    energy, freqs = figures(folder)
    if abs(energy - ENERGY) > 1e-7 * ENERGY:
        fail(f"{what}: strain energy {energy}, expected {ENERGY}")
    if len(freqs) != 6 or any(abs(a - b) > 1e-7 * b for a, b in zip(freqs, FREQUENCIES)):
        fail(f"{what}: frequencies {freqs}, expected {FREQUENCIES}")
    print(f"ok   {what}: strain energy {energy:.10g}, frequencies {', '.join(f'{f:.7g}' for f in freqs)}")


def main():
    meshtie = os.path.abspath(sys.argv[1])
    mpirun = shutil.which("mpirun") or shutil.which("mpiexec")
    with tempfile.TemporaryDirectory() as work:
        job = os.path.join(work, "job")
        os.mkdir(job)
        for f in ["split_cantilever.inp", "split_cantilever_material.inc"]:
            shutil.copy(os.path.join(MESHES, f), job)
        elsewhere = os.path.join(work, "elsewhere")
        os.mkdir(elsewhere)
        deck = os.path.join(job, "split_cantilever.inp")

        # 1. the deck alone, from another working directory
        r = run([meshtie, deck], elsewhere)
        folder = os.path.join(elsewhere, "split_cantilever-results")
        for f in ["deck.prm", "deck.msh", "summary.json", "original.prm"]:
            if not os.path.exists(os.path.join(folder, f)):
                fail(f"meshtie deck.inp wrote no {f} into {folder}")
        if "Deck " not in r.stdout or "translated" not in r.stdout:
            fail("the log does not say that a deck was translated")
        same(folder, "meshtie split_cantilever.inp")

        # 2. the kept translation, rerun
        run([meshtie, os.path.join(folder, "deck.prm"), "--set", "Output/Directory=rerun"], elsewhere)
        same(os.path.join(elsewhere, "rerun"), "meshtie <folder>/deck.prm (the kept translation)")

        # 3. two ranks
        if mpirun:
            run([mpirun, "-np", "2", "--oversubscribe", meshtie, deck, "--set",
                 "Output/Directory=two-ranks"], elsewhere)
            same(os.path.join(elsewhere, "two-ranks"), "mpirun -np 2 meshtie split_cantilever.inp")

        # 4. validate, dry run
        run([meshtie, "--validate", deck], elsewhere)
        run([meshtie, "--dry-run", deck], elsewhere)
        print("ok   --validate and --dry-run of the deck exit 0")

        # 5. a raised order
        r = run([meshtie, deck, "--set", "Body defaults/Polynomial degree=3", "--set",
                 "Output/Directory=p3", "--set", "Analysis=static"], elsewhere)
        if "Body LEFT: 16 cells, p = 3" not in r.stdout or "Body RIGHT: 4 cells, p = 3" not in r.stdout:
            fail("--set 'Body defaults/Polynomial degree=3' did not raise the deck's bodies to p = 3:\n" + r.stdout)
        energy = json.load(open(os.path.join(elsewhere, "p3", "summary.json")))["cycles"][0]["results"]["strain_energy"]
        if not ENERGY < energy < 1.01 * ENERGY:
            fail(f"the energy at p = 3, {energy}, is not a little above the one at p = 2, {ENERGY}")
        print(f"ok   the deck at p = 3 (raised over its C3D20): strain energy {energy:.10g} > {ENERGY:.10g}")

        # 6. the same deck spelled otherwise
        text = open(deck).read()
        variants = {
            "ENCASTRE": text.replace("*BOUNDARY\nNFIX, 1, 3\n", "*BOUNDARY\nNFIX, ENCASTRE\n"),
            "dofs in two lines": text.replace("*BOUNDARY\nNFIX, 1, 3\n", "*BOUNDARY\nNFIX, 1, 1\nNFIX, 2, 3, 0.\n"),
            "a continued keyword line": text.replace("*SOLID SECTION, ELSET=LEFT, MATERIAL=STEEL",
                                                     "*SOLID SECTION, ELSET=LEFT,\n   MATERIAL=STEEL"),
        }
        for name, deck_text in variants.items():
            if deck_text == text:
                fail(f"the '{name}' variant did not change the deck")
            path = os.path.join(job, "variant.inp")
            open(path, "w").write(deck_text)
            run([meshtie, path, "--set", "Output/Directory=variant"], elsewhere)
            same(os.path.join(elsewhere, "variant"), f"the deck with {name}")

        # 7. broken decks
        broken = {
            "missing include": (text.replace("split_cantilever_material.inc", "no_such_file.inc"),
                                "no_such_file.inc"),
            "undefined node": (text.replace("*ELEMENT, TYPE=C3D20, ELSET=RIGHT\n1001, 1001,",
                                            "*ELEMENT, TYPE=C3D20, ELSET=RIGHT\n1001, 99999,"),
                               "node 99999"),
            "undefined surface": (text.replace("SLEFT, SRIGHT", "SLEFT, SNONE"), "SNONE"),
            "short element": (open(os.path.join(MESHES, "split_cantilever_c3d8.inp")).read()
                              .replace("\n1, 1, 2, 7, 6, 16, 17, 22, 21\n", "\n1, 1, 2, 7, 6, 16, 17, 22\n"),
                              "has 7 nodes"),
        }
        for name, (deck_text, expected) in broken.items():
            path = os.path.join(job, "broken.inp")
            if deck_text == text:
                fail(f"the '{name}' mutation did not change the deck")
            open(path, "w").write(deck_text)
            r = run([meshtie, path], elsewhere, expect=1)
            lines = [l for l in r.stderr.splitlines() if l.startswith("meshtie: error")]
            if len(lines) != 1 or expected not in lines[0] or "broken.inp" not in lines[0]:
                fail(f"the {name} deck: expected one message naming broken.inp and '{expected}', got:\n"
                     + r.stderr)
            print(f"ok   a deck with a {name} is refused: {lines[0][:150]}...")
    print("all checks passed")


if __name__ == "__main__":
    main()
