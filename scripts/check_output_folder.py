#!/usr/bin/env python3
"""A run owns only the files it wrote (ctest unit/output_folder).

Runs meshtie (the executable given as the first argument) on a two-body tied
scene whose body names are not file-name safe ('Base Plate:1', 'arm/2', and
'arm_2', which the first two would collide with), into one output folder:

1. static + modal: every file in the folder is in its manifest
   meshtie-files.txt and every listed file but the temporary one exists; the
   graphics are named from safe body names, the multiblock of each step
   (static_00.vtm, modes_NN.vtm) names its blocks after the bodies, and a mode
   file holds no empty interface-traction field;
2. a user's own files (static-my-own.csv, notes.txt) are put in the folder,
   then a static-only rerun: the user's files are kept, no file of the modal
   run is left (modes.pvd, mode-*.vtu);
3. a run killed (SIGKILL) while it solves: the previous run's summary.json is
   still there, unchanged; the next run removes the killed run's files and
   writes its own summary;
4. the input inside the folder under a name meshtie writes (parameters.prm):
   refused with a message, non-zero exit, the input unchanged;
5. a job folder holding a deck and its mesh, run from another working
   directory: the mesh's relative path is found beside the deck;
6. a folder in the way of a graphics file: the run fails after the solve with
   meshtie's message naming the file, no stack trace;
7. a meshtie.lock left behind that names a live process (PID 1 on this host)
   but that no process holds: the next run takes the folder;
8. a folder held (another process holds meshtie.lock with flock): a run is
   refused with the reason, non-zero exit, and runs once the holder is gone;
9. ten pairs of runs started at the same instant into one folder: never do
   both share it (one is refused, or on a loaded machine one runs after the
   other; the folder's input and summary always belong to one run).

Prints what it checked; exits non-zero on the first failed check.
"""
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time

SCENE = """
set Analysis  = {analysis}
set Bodies    = Base Plate:1, arm/2, arm_2
set Materials = m
subsection Material m
  set Young's modulus = 1000
  set Poisson's ratio = 0.3
  set Density         = 1
end
subsection Body Base Plate:1
  set Material            = m
  set Polynomial degree   = {p}
  set Boundary conditions = clamp
  subsection Mesh
    set Source       = box
    set Lower corner = 0, 0, 0
    set Upper corner = 1, 1, 1
    set Subdivisions = {n}, {n}, {n}
  end
  subsection Boundary condition clamp
    set Type         = fixed
    set Boundary ids = 0
  end
end
subsection Body arm/2
  set Material            = m
  set Polynomial degree   = 2
  set Boundary conditions = load
  subsection Mesh
    set Source       = box
    set Lower corner = 1, 0, 0
    set Upper corner = 2, 1, 1
    set Subdivisions = 2, 2, 2
  end
  subsection Boundary condition load
    set Type         = traction
    set Boundary ids = 1
    set Traction     = 0; 0; -1
  end
end
subsection Body arm_2
  set Material            = m
  set Polynomial degree   = 2
  subsection Mesh
    set Source       = box
    set Lower corner = 0, 1, 0
    set Upper corner = 1, 2, 1
    set Subdivisions = 2, 2, 2
  end
end
subsection Modal analysis
  set Number of modes = 3
end
subsection Solver
  set Type = direct
end
subsection Output
  set Directory = {directory}
  set Graphics  = vtu
end
"""

BESIDE = """
set Bodies    = cube
set Materials = m
subsection Material m
  set Young's modulus = 200
  set Poisson's ratio = 0.25
end
subsection Body cube
  set Material            = m
  set Polynomial degree   = 2
  set Boundary conditions = base, top
  subsection Mesh
    set Source    = gmsh
    set File name = hex_cube.msh
  end
  subsection Boundary condition base
    set Type         = fixed
    set Boundary ids = 1
  end
  subsection Boundary condition top
    set Type         = traction
    set Boundary ids = 2
    set Traction     = 0.1; 0; -0.2
  end
end
subsection Output
  set Directory = {directory}
  set Graphics  = none
end
"""

failures = 0


def check(ok, what):
    global failures
    print(("ok:     " if ok else "FAILED: ") + what)
    if not ok:
        failures += 1
        sys.exit(1)


def run(meshtie, deck, wait=True, pause=None):
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    if pause:
        env["MESHTIE_TEST_LOCK_PAUSE"] = pause  # the test hook of output_folder.cc
    p = subprocess.Popen([meshtie, deck], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                         env=env, text=True)
    if not wait:
        return p
    out, _ = p.communicate(timeout=600)
    return p.returncode, out


def fnv1a64(path):
    """The input hash summary.json records (output_folder.cc)."""
    h = 1469598103934665603
    with open(path, "rb") as f:
        for c in f.read():
            h = ((h ^ c) * 1099511628211) % (1 << 64)
    return "fnv1a64:%x" % h


def manifest(folder):
    with open(os.path.join(folder, "meshtie-files.txt")) as f:
        return [l.strip() for l in f if l.strip() and not l.startswith("#")]


def check_manifest(folder, user_files=()):
    listed = manifest(folder)
    present = sorted(os.listdir(folder))
    unlisted = [f for f in present
                if f not in listed and f not in user_files and f != "meshtie-files.txt"]
    missing = [f for f in listed if f not in present and f != "summary.json.tmp"]
    check(not unlisted, "every file of the folder is the run's (listed) or the user's: "
          + (", ".join(unlisted) if unlisted else "none other"))
    check(not missing, "every listed file exists: " + (", ".join(missing) if missing else "yes"))
    return listed


def main():
    meshtie = os.path.abspath(sys.argv[1])
    top = tempfile.mkdtemp(prefix="meshtie_output_folder_")
    folder = os.path.join(top, "out")
    deck = os.path.join(top, "deck.prm")

    def write_deck(analysis, p=2, n=2, path=deck):
        with open(path, "w") as f:
            f.write(SCENE.format(analysis=analysis, p=p, n=n, directory=folder))

    # 1. static + modal
    write_deck("static, modal")
    rc, out = run(meshtie, deck)
    check(rc == 0, "static + modal run exits 0")
    listed = check_manifest(folder)
    for f in ["summary.json", "original.prm", "parameters.prm", "log.txt", "static.pvd",
              "modes.pvd", "static-Base_Plate_1_00.vtu", "static-arm_2_00.vtu",
              "static-arm_2-3_00.vtu", "mode-arm_2-3_03.vtu"]:
        check(f in listed, "listed and written: " + f)
    with open(os.path.join(folder, "modes.pvd")) as f:
        pvd = f.read()
    check('file="modes_03.vtm"' in pvd, "modes.pvd: one multiblock per mode")
    for vtm in ["static_00.vtm", "modes_03.vtm"]:
        check(vtm in listed, "listed and written: " + vtm)
        with open(os.path.join(folder, vtm)) as f:
            blocks = f.read()
        check('name="Base Plate:1"' in blocks and 'name="arm/2"' in blocks and
              'name="arm_2"' in blocks, vtm + " names its blocks after the bodies")
    with open(os.path.join(folder, "mode-arm_2_01.vtu"), errors="replace") as f:
        mode_vtu = f.read()
    check("interface_traction" not in mode_vtu, "a mode file has no (empty) interface-traction field")
    with open(os.path.join(folder, "summary.json")) as f:
        first_summary = f.read()

    # 2. the user's files and a static-only rerun
    for name in ["static-my-own.csv", "notes.txt"]:
        with open(os.path.join(folder, name), "w") as f:
            f.write("mine\n")
    write_deck("static")
    rc, out = run(meshtie, deck)
    check(rc == 0, "static rerun exits 0")
    present = os.listdir(folder)
    check("static-my-own.csv" in present and "notes.txt" in present, "the user's files are kept")
    stale = [f for f in present if f.startswith("mode")]
    check(not stale, "no file of the modal run is left: " + (", ".join(stale) if stale else "none"))
    check_manifest(folder, user_files=("static-my-own.csv", "notes.txt"))
    with open(os.path.join(folder, "summary.json")) as f:
        second_summary = f.read()
    check(second_summary != first_summary, "the rerun wrote its own summary")

    # 3. a run killed while it solves keeps the previous summary
    write_deck("static, modal", p=6, n=6)
    p = run(meshtie, deck, wait=False)
    log = os.path.join(folder, "log.txt")
    started = time.time()
    while time.time() - started < 120 and p.poll() is None:
        if os.path.exists(log) and "Total DoFs" in open(log, errors="replace").read():
            break
        time.sleep(0.05)
    check(p.poll() is None, "the long run is still running when killed")
    p.send_signal(signal.SIGKILL)
    p.wait()
    with open(os.path.join(folder, "summary.json")) as f:
        check(f.read() == second_summary, "after the kill the previous summary.json is intact")
    write_deck("static")
    rc, out = run(meshtie, deck)
    check(rc == 0, "the run after the kill exits 0")
    check_manifest(folder, user_files=("static-my-own.csv", "notes.txt"))
    with open(os.path.join(folder, "summary.json")) as f:
        check(json.load(f).get("complete") is True, "and writes a complete summary")

    # 4. the input in the folder under a name meshtie writes
    inside = os.path.join(folder, "parameters.prm")
    write_deck("static", path=inside)
    with open(inside) as f:
        before = f.read()
    rc, out = run(meshtie, inside)
    check(rc != 0, "an input named like meshtie's parameters.prm inside the folder is refused")
    check("would destroy its own input" in out, "with the reason")
    with open(inside) as f:
        check(f.read() == before, "and the input is unchanged")

    # 5. a job folder (deck + mesh) run from elsewhere: the mesh's relative
    # path is found beside the deck
    job = os.path.join(top, "job")
    os.makedirs(job)
    shutil.copy(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "meshes",
                             "hex_cube.msh"), job)
    with open(os.path.join(job, "deck.prm"), "w") as f:
        f.write(BESIDE.format(directory=os.path.join(job, "results")))
    cwd = os.getcwd()
    os.chdir(top)
    try:
        rc, out = run(meshtie, os.path.join("job", "deck.prm"))
    finally:
        os.chdir(cwd)
    check(rc == 0 and "Body cube" in out,
          "a mesh path relative to the deck's folder is found from another working directory")

    # 6. a graphics file that cannot be written (a folder of its name in the
    # way): a clear error naming the file, after the solve, no stack trace
    write_deck("static")
    blocked = os.path.join(folder, "static-arm_2_00.vtu")
    if os.path.exists(blocked):
        os.remove(blocked)
    os.makedirs(blocked)
    rc, out = run(meshtie, deck)
    check(rc == 1, "a graphics file blocked by a folder fails the run (exit 1)")
    check("cannot write the graphics file '" + blocked + "'" in out and "Stacktrace" not in out,
          "naming the file and its cause, in meshtie's words")
    os.rmdir(blocked)

    # 7. a stale lock file naming a live process that holds no lock
    write_deck("static", p=1, n=2)
    with open(os.path.join(folder, "meshtie.lock"), "w") as f:
        f.write("1 %s 2026-01-01T00:00:00\n" % socket.gethostname())
    rc, out = run(meshtie, deck)
    check(rc == 0, "a lock file that no process holds does not block the folder (it names PID 1)")

    # 8. a folder held by another process
    holder = subprocess.Popen([sys.executable, "-c",
                               "import fcntl, sys, time\n"
                               "f = open(sys.argv[1], 'a')\n"
                               "fcntl.flock(f, fcntl.LOCK_EX)\n"
                               "print('held', flush=True)\n"
                               "time.sleep(60)\n",
                               os.path.join(folder, "meshtie.lock")],
                              stdout=subprocess.PIPE, text=True)
    check(holder.stdout.readline().strip() == "held", "a helper process holds meshtie.lock")
    rc, out = run(meshtie, deck)
    check(rc != 0 and "another meshtie run holds the output folder" in out,
          "a run into a held folder is refused with the reason")
    holder.kill()
    holder.wait()
    rc, out = run(meshtie, deck)
    check(rc == 0, "once the holder is gone the next run takes the folder")

    # 9. pairs of runs started at the same instant, of two decks that differ
    # by a comment. On a loaded machine one may start only after the other
    # has finished, and both run, one after the other: then the folder is the
    # second's alone (its original.prm is the input its summary.json names).
    # Two runs sharing the folder leave the input of one and the summary of
    # the other (the fault of the create-then-write lock)
    decks = [os.path.join(top, "pair_a.prm"), os.path.join(top, "pair_b.prm")]
    for k, path in enumerate(decks):
        write_deck("static", p=1, n=2, path=path)
        with open(path, "a") as f:
            f.write("# run %s of a pair\n" % "ab"[k])
    refused_pairs = mixed = 0
    for _ in range(10):
        a = run(meshtie, decks[0], wait=False)
        b = run(meshtie, decks[1], wait=False)
        outs = [a.communicate(timeout=600)[0], b.communicate(timeout=600)[0]]
        codes = [a.returncode, b.returncode]
        if codes.count(0) == 1:
            refused_pairs += 1
            refused = outs[codes.index(0) ^ 1]
            check("another meshtie run holds the output folder" in refused,
                  "the other run of a pair is refused because the folder is held")
        elif codes.count(0) == 2:
            with open(os.path.join(folder, "summary.json")) as f:
                named = json.load(f).get("input_hash")
            if named != fnv1a64(os.path.join(folder, "original.prm")):
                mixed += 1
        else:
            check(False, "one run of a simultaneous pair runs (exit codes %s)" % codes)
    check(mixed == 0, "no pair of simultaneous runs shared the folder (%d of 10 did; in %d one "
          "was refused, in the others one ran after the other)" % (mixed, refused_pairs))
    with open(os.path.join(folder, "summary.json")) as f:
        check(json.load(f).get("complete") is True, "the folder ends with a complete summary")

    # 10. the race forced by the test hook (MESHTIE_TEST_LOCK_PAUSE): run a
    # opens meshtie.lock and waits 10 s before locking it; run b starts once
    # a has opened it, locks and holds the folder 12 s. When a wakes the
    # folder is b's: a is refused naming b's process, b runs, and the folder
    # is b's alone.
    lock = os.path.join(folder, "meshtie.lock")
    if os.path.exists(lock):
        os.remove(lock)
    a = run(meshtie, decks[0], wait=False, pause="open:10")
    t0 = time.time()
    while not os.path.exists(lock) and time.time() - t0 < 60:
        time.sleep(0.05)
    b = run(meshtie, decks[1], wait=False, pause="locked:12")
    held_by_b = False
    while a.poll() is None and not held_by_b and time.time() - t0 < 60:
        with open(lock) as f:
            held_by_b = f.read().split(" ")[0] == str(b.pid)
        time.sleep(0.05)
    check(held_by_b and a.poll() is None, "forced race: b locked the folder while a waited "
          "between opening the lock and locking it")
    out_a, out_b = a.communicate(timeout=600)[0], b.communicate(timeout=600)[0]
    check(a.returncode != 0 and "another meshtie run holds the output folder" in out_a and
          "process %d" % b.pid in out_a,
          "forced race: the run that opened the lock first but locked it second is refused, "
          "naming the holder's process")
    check(b.returncode == 0, "forced race: the run holding the lock runs")
    with open(os.path.join(folder, "summary.json")) as f:
        named = json.load(f).get("input_hash")
    check(named == fnv1a64(os.path.join(folder, "original.prm")) and
          named == fnv1a64(decks[1]), "forced race: the folder holds the holder's input and summary")
    # and the lock file removed under a waiting run: a opens it and waits
    # 8 s, b takes it, runs and removes it on its exit; a's lock is then on a
    # file that is gone (the inode check), so a takes a new one and runs after b
    a = run(meshtie, decks[0], wait=False, pause="open:8")
    t0 = time.time()
    while not os.path.exists(lock) and time.time() - t0 < 60:
        time.sleep(0.05)
    rc_b, out_b = run(meshtie, decks[1])
    out_a = a.communicate(timeout=600)[0]
    check(rc_b == 0 and a.returncode == 0,
          "forced race: a run whose lock file was removed while it waited runs after the other "
          "(exit codes %s, %s)" % (a.returncode, rc_b))
    with open(os.path.join(folder, "summary.json")) as f:
        named = json.load(f).get("input_hash")
    check(named == fnv1a64(decks[0]), "forced race: the folder is then the later run's")

    shutil.rmtree(top)
    print("all checks passed")


if __name__ == "__main__":
    main()
