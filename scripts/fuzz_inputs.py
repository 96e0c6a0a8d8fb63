#!/usr/bin/env python3
"""Fuzz meshtie's inputs: mutate the parameter files and gmsh meshes of the test
suite and check that every mutant ends in a result or a clear error, never in a
crash, a hang, or deal.II's own wording (issue #28).

    python3 scripts/fuzz_inputs.py build/meshtie -n 2000            # 1 rank
    python3 scripts/fuzz_inputs.py build/meshtie -n 200 --ranks 2   # mpirun -np 2
    python3 scripts/fuzz_inputs.py build/meshtie -n 500 --kind msh  # meshes only
    python3 scripts/fuzz_inputs.py build/meshtie -n 500 --kind inp  # CalculiX/Abaqus decks only
    python3 scripts/fuzz_inputs.py build/meshtie -n 10000 -j 2      # 2 at a time

Mutations (grammar-aware where it is cheap): a line deleted or duplicated, two
numbers swapped, a number replaced by a huge, negative, zero, non-integer, nan
or inf value, a word replaced by another word of the file, the file truncated at
a random byte, random bytes inserted. Parameter-file mutants are run as they are
(paths of .prm.in files resolved); mesh mutants are read by the deck of the
suite that reads the original mesh, pointed at the mutant.

Each run's outcome:
  result       exit 0
  clear error  exit 1, 5 or 6 with meshtie's 'meshtie: error' or 'Error:' line, printed once per
               message (under MPI: rank 0 only), no deal.II wording
  unclear      a non-zero exit whose message is deal.II's ('An error occurred in
               line', 'Stacktrace'), a message printed by several ranks, or none
  crash        killed by a signal, or exit status other than 0 and 1
  hang         still running after --timeout seconds
The inputs of every outcome other than 'result' and 'clear error' are kept under
--keep for reproduction. Prints the counts; exits 1 if any crash, hang or unclear
outcome occurred (the fuzz is a tool, not a ctest: it has no fixed answer).
"""
import argparse
import concurrent.futures
import glob
import os
import random
import re
import shutil
import subprocess
import sys
import tempfile
import threading
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
NUMBER = re.compile(r"(?<![\w.])[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?(?![\w.])")
WEIRD = ["1e12", "-27", "0", "-1", "2.5", "1e308", "-1e308", "nan", "inf", "1e-300",
         "99999999999999999999", "3"]


def mutate(text, rng):
    lines = text.split("\n")
    kind = rng.choice(["delete", "duplicate", "swap", "number", "number", "number",
                       "word", "truncate", "bytes"])
    if kind == "delete" and len(lines) > 1:
        del lines[rng.randrange(len(lines))]
    elif kind == "duplicate" and lines:
        k = rng.randrange(len(lines))
        lines.insert(k, lines[k])
    elif kind in ("swap", "number"):
        spots = [(i, m.start(), m.end()) for i, l in enumerate(lines)
                 for m in NUMBER.finditer(l)]
        if not spots:
            return mutate(text, rng)
        if kind == "swap" and len(spots) > 1:
            (i, a, b), (j, c, d) = rng.sample(spots, 2)
            x, y = lines[i][a:b], lines[j][c:d]
            if i == j:
                if a > c:
                    a, b, c, d, x, y = c, d, a, b, y, x
                lines[i] = lines[i][:a] + y + lines[i][b:c] + x + lines[i][d:]
            else:
                lines[i] = lines[i][:a] + y + lines[i][b:]
                lines[j] = lines[j][:c] + x + lines[j][d:]
        else:
            i, a, b = rng.choice(spots)
            lines[i] = lines[i][:a] + rng.choice(WEIRD) + lines[i][b:]
    elif kind == "word":
        words = re.findall(r"[A-Za-z_$][\w$]*", text)
        if len(words) > 1:
            i = rng.randrange(len(lines))
            ws = list(re.finditer(r"[A-Za-z_$][\w$]*", lines[i]))
            if ws:
                m = rng.choice(ws)
                lines[i] = lines[i][:m.start()] + rng.choice(words) + lines[i][m.end():]
    elif kind == "truncate":
        return text[: rng.randrange(max(1, len(text)))]
    elif kind == "bytes":
        k = rng.randrange(max(1, len(text)))
        junk = "".join(chr(rng.randrange(1, 256)) for _ in range(rng.randrange(1, 8)))
        return text[:k] + junk + text[k:]
    return "\n".join(lines)


def seeds(kind):
    """(deck text, mesh path or None, folder of the original): the suite's inputs."""
    out = []
    for path in sorted(glob.glob(os.path.join(ROOT, "tests", "*", "*.prm")) +
                       glob.glob(os.path.join(ROOT, "tests", "*", "*.prm.in"))):
        text = open(path, encoding="utf-8", errors="replace").read()
        folder = os.path.dirname(path)
        text = text.replace("@SOURCE_DIR@", folder)
        # heavy decks (modal CubeSat, target runs) make slow mutants: skip
        if "cubesat" in path or "Target accuracy" in text:
            continue
        meshes = re.findall(r"(?:File name|Bodies from file)\s*=\s*(\S+\.msh)", text) + \
            re.findall(r"Input deck\s*=\s*(\S+\.inp)", text)
        out.append((path, text, meshes, folder))
    if kind == "prm":
        return out
    if kind == "inp":
        return [(p, t, [m for m in ms if m.endswith(".inp")], f) for p, t, ms, f in out
                if any(m.endswith(".inp") for m in ms)]
    with_mesh = [s for s in out if s[2]]
    return with_mesh if kind == "msh" else out


def classify(rc, timed_out, stdout, stderr, ranks):
    text = stdout + stderr
    if timed_out:
        return "hang"
    if rc == 0:
        return "result"
    # meshtie's statuses (README, "Exit status"): 1 input error, 5 failed
    # computation, 6 failed verification are its own clear errors; 4 (a rank
    # out of memory) is no answer to a broken input; 3 (internal), signals and
    # any other status are crashes
    if rc == 4:
        return "unclear"
    if rc < 0 or rc not in (1, 5, 6):
        return "crash"
    if "An error occurred in line" in text or "Stacktrace" in text:
        return "unclear"
    messages = [l for l in text.split("\n") if l.startswith("meshtie: error") or
                l.startswith("Error:") or l.startswith("meshtie: ")]
    if not messages:
        return "unclear"
    if ranks > 1 and len(set(messages)) < len(messages):
        return "unclear"
    return "clear error"


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("meshtie")
    ap.add_argument("-n", type=int, default=200, help="mutants to run")
    ap.add_argument("--ranks", type=int, default=1)
    ap.add_argument("--kind", choices=["all", "prm", "msh", "inp"], default="all")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--timeout", type=float, default=300,
                    help="seconds; a loaded machine makes the slower decks take minutes")
    ap.add_argument("--keep", default="fuzz-findings")
    ap.add_argument("-j", "--jobs", type=int, default=1,
                    help="mutants run at the same time (each with --ranks ranks)")
    args = ap.parse_args()
    meshtie = os.path.abspath(args.meshtie)
    pool = seeds(args.kind)
    counts = {k: 0 for k in ["result", "clear error", "unclear", "crash", "hang"]}
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               OMPI_MCA_rmaps_base_oversubscribe="1")
    lock = threading.Lock()
    done = [0]
    start = time.time()

    def run_one(n):
        # every mutant has its own generator: the same mutants whatever --jobs is
        rng = random.Random("%d/%d" % (args.seed, n))
        path, text, meshes, folder = rng.choice(pool)
        work = tempfile.mkdtemp(prefix="meshtie-fuzz-")
        try:
            deck = text
            target = "deck"
            if meshes and (args.kind in ("msh", "inp") or (args.kind == "all" and rng.random() < 0.4)):
                mesh = rng.choice(meshes)
                source = mesh if os.path.isabs(mesh) else os.path.join(folder, mesh)
                if os.path.exists(source):
                    body = open(source, encoding="utf-8", errors="replace").read()
                    mutant = "mutant" + os.path.splitext(source)[1]
                    with open(os.path.join(work, mutant), "w", encoding="utf-8",
                              errors="surrogateescape") as f:
                        f.write(mutate(body, rng))
                    # a deck's *INCLUDE files beside it
                    for inc in glob.glob(os.path.join(os.path.dirname(source), "*.inc")):
                        shutil.copy(inc, work)
                    deck = deck.replace(mesh, os.path.join(work, mutant))
                    target = "mesh " + os.path.basename(source)
            else:
                deck = mutate(deck, rng)
            # results go to the temporary folder, whatever the deck says
            deck = re.sub(r"(?m)^\s*set\s+Directory\s*=.*$", "", deck)
            directory = "  set Directory = " + os.path.join(work, "out") + "\n"
            opened = re.search(r"(?m)^\s*subsection\s+Output\s*\n", deck)
            if opened:
                deck = deck[:opened.end()] + directory + deck[opened.end():]
            else:
                deck += "\nsubsection Output\n" + directory + "end\n"
            with open(os.path.join(work, "mutant.prm"), "w", encoding="utf-8",
                      errors="surrogateescape") as f:
                f.write(deck)
            cmd = [meshtie, "mutant.prm"]
            if args.ranks > 1:
                cmd = ["mpirun", "-np", str(args.ranks)] + cmd
            timed_out = False
            try:
                p = subprocess.run(cmd, cwd=work, capture_output=True, timeout=args.timeout,
                                   env=env)
                rc, so, se = p.returncode, p.stdout.decode(errors="replace"), \
                    p.stderr.decode(errors="replace")
            except subprocess.TimeoutExpired as e:
                timed_out, rc = True, None
                so = (e.stdout or b"").decode(errors="replace")
                se = (e.stderr or b"").decode(errors="replace")
            outcome = classify(rc, timed_out, so, se, args.ranks)
            if outcome not in ("result", "clear error"):
                keep = os.path.join(args.keep, "%s-%05d" % (outcome.replace(" ", "_"), n))
                shutil.copytree(work, keep, ignore=shutil.ignore_patterns("out"))
                with open(os.path.join(keep, "what.txt"), "w") as f:
                    f.write("seed deck %s, mutated %s, exit %s\n--- stdout\n%s\n--- stderr\n%s\n"
                            % (os.path.relpath(path, ROOT), target, rc, so[-4000:], se[-4000:]))
                print("%s: %s (%s, exit %s) -> %s" % (outcome, os.path.relpath(path, ROOT),
                                                      target, rc, keep), flush=True)
        finally:
            shutil.rmtree(work, ignore_errors=True)
        with lock:
            counts[outcome] += 1
            done[0] += 1
            if done[0] % 100 == 0:
                print("  %d so far (%.0f s): " % (done[0], time.time() - start) +
                      ", ".join("%d %s" % (v, k) for k, v in counts.items()), flush=True)

    with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool_:
        for f in [pool_.submit(run_one, n) for n in range(args.n)]:
            f.result()
    print("%d mutants on %d rank(s) in %.0f s: " % (args.n, args.ranks, time.time() - start) +
          ", ".join("%d %s" % (v, k) for k, v in counts.items()))
    return 1 if counts["unclear"] + counts["crash"] + counts["hang"] else 0


if __name__ == "__main__":
    sys.exit(main())
