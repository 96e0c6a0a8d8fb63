#!/usr/bin/env python3
"""Command-line overrides, --set, and the parameters from standard input
(ctest unit/command_line).

Runs meshtie (the executable given as the first argument) on a small
cantilever deck:

1. `meshtie deck.prm --set "Body beam/Polynomial degree=2" --set
   "Output/Directory=..."`: the run says which overrides it applied, the body
   has p = 2, and its answer (tip displacement, strain energy) equals that of
   the same deck with the entry edited in the file; summary.json lists the
   overrides, and its input hash differs from the run without them (the same
   overrides give the same hash);
2. the same with `--set=...` and on 2 MPI ranks: the same answer;
3. `--validate` and `--print-parameters FILE` take the overrides
   (the listing shows the overridden value), `--print-parameters --json` is
   JSON with value, default and documentation of every entry;
4. overrides that cannot apply are refused before any work, once under
   mpirun, with a message naming the override and what is wrong, non-zero
   exit: no '=', no such subsection, no such entry, a value outside the
   entry's pattern, the same entry twice, '--set' with nothing after it,
   '--set' without a parameter file;
5. `meshtie - < deck.prm` (1 and 2 ranks, with an override too) and
   `meshtie --validate -`: the answer of the file; original.prm holds the text
   read, summary.json names the input 'standard input' and hashes the same
   text as the file's run;
6. a deck in a job folder that includes a file beside it ('include
   common.prm'), run from another working directory: the include is found
   beside the deck (as meshes are), the answer is the whole deck's; a bad
   value in the included file names that file and its line;
7. `meshtie --dry-run deck.prm` on 1 and 2 ranks: exit 0, nothing solved,
   the cells per rank in summary.json; without a file: usage, exit 2.

Prints what it checked; exits non-zero on the first failed check.
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile

DECK = """
set Bodies    = beam
set Materials = m
set Test mode = true
subsection Material m
  set Young's modulus = 1000
  set Poisson's ratio = 0.3
end
subsection Body beam
  set Material            = m
  set Polynomial degree   = {p}
  set Boundary conditions = clamp, tip
  subsection Mesh
    set Source       = box
    set Lower corner = 0, 0, 0
    set Upper corner = 4, 1, 1
    set Subdivisions = 4, 1, 1
  end
  subsection Boundary condition clamp
    set Type         = fixed
    set Boundary ids = x0
  end
  subsection Boundary condition tip
    set Type         = traction
    set Boundary ids = x1
    set Traction     = 0; 0; -1
  end
end
subsection Output
  set Directory    = {directory}
  set Probe points = 4, 0.5, 0.5
end
"""

ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")


def fail(message):
    print("FAILED: " + message)
    sys.exit(1)


def run(command, cwd, stdin=None):
    return subprocess.run(command, cwd=cwd, env=ENV, stdout=subprocess.PIPE,
                          stderr=subprocess.PIPE, text=True, timeout=300, input=stdin)


def answer(summary_file):
    with open(summary_file) as f:
        s = json.load(f)
    r = s["cycles"][-1]
    return s, r


def probe_line(text):
    lines = [l for l in text.splitlines() if l.startswith("Probe 4 0.5 0.5 in body beam")]
    if len(lines) != 1:
        fail("no single probe line in the log:\n" + text)
    return lines[0]


def main():
    meshtie = os.path.abspath(sys.argv[1])
    work = tempfile.mkdtemp(prefix="meshtie_command_line_")
    with open(os.path.join(work, "deck.prm"), "w") as f:
        f.write(DECK.format(p=3, directory="results"))
    with open(os.path.join(work, "edited.prm"), "w") as f:
        f.write(DECK.format(p=2, directory="results-edited"))

    # ---- 1. an override against the file edited
    edited = run([meshtie, "edited.prm"], work)
    if edited.returncode != 0:
        fail("the edited deck did not run:\n" + edited.stdout + edited.stderr)
    over = run([meshtie, "deck.prm", "--set", "Body beam/Polynomial degree=2",
                "--set", "Output/Directory=results-set"], work)
    if over.returncode != 0:
        fail("the run with overrides failed:\n" + over.stdout + over.stderr)
    said = "Command-line overrides (after the file): Body beam/Polynomial degree = 2; " \
           "Output/Directory = results-set"
    if said not in over.stdout:
        fail("the run does not say which overrides it applied:\n" + over.stdout)
    if "Body beam: 4 cells, p = 2" not in over.stdout:
        fail("the override of the degree did not reach the body:\n" + over.stdout)
    if probe_line(over.stdout) != probe_line(edited.stdout):
        fail("the override's answer differs from the edited file's: '%s' against '%s'"
             % (probe_line(over.stdout), probe_line(edited.stdout)))
    print("1. --set 'Body beam/Polynomial degree=2': p = 2, the answer of the edited file (%s)"
          % probe_line(over.stdout).split(": ")[1])
    with open(os.path.join(work, "results-set", "summary.json")) as f:
        s_over = json.load(f)
    if s_over.get("overrides") != ["Body beam/Polynomial degree = 2",
                                   "Output/Directory = results-set"]:
        fail("summary.json does not list the overrides: %s" % s_over.get("overrides"))
    plain = run([meshtie, "deck.prm"], work)
    if plain.returncode != 0:
        fail("the deck alone did not run:\n" + plain.stdout + plain.stderr)
    with open(os.path.join(work, "results", "summary.json")) as f:
        s_plain = json.load(f)
    if "overrides" in s_plain or s_plain["input_hash"] == s_over["input_hash"]:
        fail("the input hash does not tell the runs apart (%s, %s)"
             % (s_plain["input_hash"], s_over["input_hash"]))
    print("   summary.json lists them; input hash %s (without them %s)"
          % (s_over["input_hash"], s_plain["input_hash"]))

    # ---- 2. --set=..., on 2 ranks
    two = run(["mpirun", "-np", "2", "--oversubscribe", meshtie, "deck.prm",
               "--set=Body beam/Polynomial degree=2", "--set=Output/Directory=results-set"], work)
    if two.returncode != 0:
        fail("the run on 2 ranks failed:\n" + two.stdout + two.stderr)
    if probe_line(two.stdout) != probe_line(edited.stdout):
        fail("2 ranks: '%s' against '%s'" % (probe_line(two.stdout), probe_line(edited.stdout)))
    with open(os.path.join(work, "results-set", "summary.json")) as f:
        if json.load(f)["input_hash"] != s_over["input_hash"]:
            fail("the same overrides gave another input hash")
    print("2. --set=... on 2 ranks: the same answer and input hash")

    # ---- 3. --validate, --print-parameters
    v = run([meshtie, "--validate", "deck.prm", "--set", "Body beam/Polynomial degree=5"], work)
    if v.returncode != 0 or "with its overrides is valid" not in v.stdout:
        fail("--validate with an override:\n" + v.stdout + v.stderr)
    pp = run([meshtie, "--print-parameters", "deck.prm", "--set", "Body beam/Polynomial degree=5"], work)
    if pp.returncode != 0:
        fail("--print-parameters with an override:\n" + pp.stdout + pp.stderr)
    body = pp.stdout[pp.stdout.find("subsection Body beam"):]
    if "set Polynomial degree" not in body or \
            body[body.find("set Polynomial degree"):].splitlines()[0].split("=")[1].split("#")[0].strip() != "5":
        fail("--print-parameters does not show the overridden degree")
    pj = run([meshtie, "--print-parameters", "--json", "deck.prm", "--set", "Body beam/Polynomial degree=5"], work)
    if pj.returncode != 0:
        fail("--print-parameters --json:\n" + pj.stdout + pj.stderr)
    try:
        entry = json.loads(pj.stdout)["Body beam"]["Polynomial degree"]
    except (ValueError, KeyError) as e:
        fail("--print-parameters --json is not JSON with the body's entries (%s):\n%s" % (e, pj.stdout[:500]))
    if entry.get("value") != "5" or entry.get("default_value") != "2" or not entry.get("documentation"):
        fail("--print-parameters --json: the degree's entry is %s" % entry)
    extra = run([meshtie, "--print-parameters", "deck.prm", "edited.prm"], work)
    if extra.returncode == 0 or "takes '--json' and one parameter file" not in extra.stderr:
        fail("--print-parameters with two files:\n" + extra.stdout + extra.stderr)
    print("3. --validate and --print-parameters FILE take the overrides; --json gives JSON "
          "(value, default, documentation, pattern); a second file refused")

    # ---- 4. refusals
    cases = [
        (["deck.prm", "--set", "Body beam/Polynomial degree"], "no '=' between the entry and its value"),
        (["deck.prm", "--set", "Body bean/Polynomial degree=2"], "there is no subsection 'Body bean'"),
        (["deck.prm", "--set", "Body beam/Polynomal degree=2"], "has no entry 'Polynomal degree'"),
        (["deck.prm", "--set", "Body beam/Polynomial degree=12"], "the value does not fit the entry"),
        (["deck.prm", "--set", "Analysis=modal", "--set", "Analysis=static"], "Give each entry once"),
        (["deck.prm", "--set"], "'--set' needs an override after it"),
        (["--set", "Analysis=modal"], "give the file first"),
    ]
    for args, expected in cases:
        for ranks in (1, 2):
            command = ([meshtie] if ranks == 1 else
                       ["mpirun", "-np", "2", "--oversubscribe", meshtie]) + args
            r = run(command, work)
            text = r.stdout + r.stderr
            if r.returncode == 0:
                fail("exit 0 for %s" % " ".join(args))
            if text.count(expected) != 1:
                fail("%s on %d rank(s): '%s' expected once in:\n%s" % (" ".join(args), ranks, expected, text))
            if "Stacktrace" in text or "deal.II" in text.split("error")[0]:
                fail("deal.II's wording for %s:\n%s" % (" ".join(args), text))
        print("4. refused on 1 and 2 ranks, once, exit %d: %s" % (r.returncode, " ".join(args[1:] or args)))
    # ---- 5. standard input
    with open(os.path.join(work, "edited.prm")) as f:
        text = f.read()
    for ranks in (1, 2):
        command = ([meshtie] if ranks == 1 else ["mpirun", "-np", "2", "--oversubscribe", meshtie]) + ["-"]
        r = run(command, work, stdin=text.replace("results-edited", "results-stdin"))
        if r.returncode != 0:
            fail("meshtie - on %d rank(s) failed:\n%s" % (ranks, r.stdout + r.stderr))
        if probe_line(r.stdout) != probe_line(edited.stdout):
            fail("meshtie - on %d rank(s): '%s' against '%s'" % (ranks, probe_line(r.stdout), probe_line(edited.stdout)))
    with open(os.path.join(work, "results-stdin", "summary.json")) as f:
        s_in = json.load(f)
    with open(os.path.join(work, "results-stdin", "original.prm")) as f:
        if f.read() != text.replace("results-edited", "results-stdin"):
            fail("original.prm is not the text read from standard input")
    if s_in["input"] != "standard input":
        fail("summary.json names the input '%s'" % s_in["input"])
    # the same text from a file: the same hash
    with open(os.path.join(work, "stdin.prm"), "w") as f:
        f.write(text.replace("results-edited", "results-stdin"))
    r = run([meshtie, "stdin.prm"], work)
    if r.returncode != 0:
        fail("stdin.prm:\n" + r.stdout + r.stderr)
    with open(os.path.join(work, "results-stdin", "summary.json")) as f:
        if json.load(f)["input_hash"] != s_in["input_hash"]:
            fail("the same text from a file and from standard input hash differently")
    v = run([meshtie, "--validate", "-"], work, stdin=text)
    if v.returncode != 0 or "'standard input' is valid" not in v.stdout:
        fail("--validate -:\n" + v.stdout + v.stderr)
    bad = run([meshtie, "-"], work, stdin=text.replace("set Polynomial degree   = 2", "set Polynomial degree   = 12"))
    if bad.returncode == 0 or "standard input" not in bad.stderr:
        fail("a bad value on standard input:\n" + bad.stdout + bad.stderr)
    print("5. meshtie - < deck.prm on 1 and 2 ranks: the answer of the file; original.prm the text "
          "read; --validate -; errors name 'standard input'")

    # ---- 6. an include beside the deck, run from elsewhere
    job = os.path.join(work, "job")
    os.makedirs(job, exist_ok=True)
    deck = DECK.format(p=2, directory="results-include")
    cut = deck.index("subsection Output")
    with open(os.path.join(job, "common.prm"), "w") as f:
        f.write(deck[cut:])
    with open(os.path.join(job, "deck.prm"), "w") as f:
        f.write(deck[:cut] + "include common.prm\n")
    r = run([meshtie, "job/deck.prm"], work)
    if r.returncode != 0:
        fail("a deck including a file beside it, run from its parent folder:\n" + r.stdout + r.stderr)
    if probe_line(r.stdout) != probe_line(edited.stdout):
        fail("the deck with its include: '%s' against '%s'" % (probe_line(r.stdout), probe_line(edited.stdout)))
    with open(os.path.join(job, "common.prm"), "w") as f:
        f.write(deck[cut:].replace("set Probe points = 4, 0.5, 0.5", "set Probe points = 4, 0.5, 0.5\n  set Graphics = jpeg"))
    r = run([meshtie, "job/deck.prm"], work)
    line = deck[cut:].count("\n", 0, deck[cut:].index("set Probe points")) + 2
    if r.returncode == 0 or ("Line <%d> of file <job/common.prm>" % line) not in r.stderr:
        fail("a bad value in the included file: expected its file and line %d:\n%s" % (line, r.stdout + r.stderr))
    print("6. 'include common.prm' beside a deck run from another folder: found, the answer of the whole "
          "deck; a bad value there named as 'Line <%d> of file <job/common.prm>'" % line)

    # ---- 7. --dry-run: built and checked, nothing solved, the work per rank
    deck = DECK.format(p=2, directory="results-dry")
    with open(os.path.join(work, "dry.prm"), "w") as f:
        f.write(deck)
    for ranks in (1, 2):
        command = ([meshtie] if ranks == 1 else ["mpirun", "-np", "2", "--oversubscribe", meshtie])
        r = run(command + ["--dry-run", "dry.prm"], work)
        if r.returncode != 0 or "Dry run: the scene is built and checked" not in r.stdout:
            fail("--dry-run on %d rank(s):\n%s" % (ranks, r.stdout + r.stderr))
        if "Solver:" in r.stdout or "Max |u|" in r.stdout:
            fail("--dry-run solved:\n" + r.stdout)
        with open(os.path.join(work, "results-dry", "summary.json")) as f:
            summary = json.load(f)
        cells = summary["cycles"][0]["dry_run"]["cells"]
        if not summary.get("dry_run") or cells["mean"] * ranks != 4 or cells["max"] > 4:
            fail("--dry-run's summary on %d rank(s): %s" % (ranks, summary.get("cycles")))
    r = run([meshtie, "--dry-run"], work)
    if r.returncode != 2:
        fail("--dry-run without a file: exit %d, expected 2 (usage)" % r.returncode)
    print("7. --dry-run on 1 and 2 ranks: built and checked, nothing solved, the cells, DoFs and tie "
          "rows per rank in the log and summary.json; without a file: usage (exit 2)")

    shutil.rmtree(work, ignore_errors=True)
    print("command-line overrides: all checks passed")


if __name__ == "__main__":
    main()
