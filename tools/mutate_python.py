"""Mutation testing of the Python with mutmut (PyPI): the engine's master, plan, observers,
sweep and SSP code and the robot's analysis (``make mutate`` runs it after the C++ mutants of
tools/mutate.py).

    python tools/mutate_python.py [--modules orchestrator.master,analysis,...] [--resume] [--out FILE]

The installed package is what the tests import, so it is staged as mutmut expects a project:
``build/mutation/src/wriggle`` (the installed package, compiled parts and FMUs included, with
this tree's Python sources), the tests and conftest.py beside it, and a pyproject.toml with the
mutmut configuration. mutmut mutates every function of the chosen modules and runs, for each
mutant, the tests that reach that function (fastest first, stopping at the first failure).

A mutant that survives is either a gap in the tests or equivalent (no test could tell it from
the original: a change of a default that is always passed, of a tolerance far below the data's
noise...). Equivalents are argued, one by one, in tools/equivalent_mutants.txt: the mutant's
name, its change as mutmut shows it, and why. An argument whose change no longer matches the
code is reported as stale and counts as a survivor. The score is killed / (mutants -
equivalent); the results file lists every survivor with its change, and every equivalent with
its argument.
"""
from __future__ import annotations

import argparse
import json
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
STAGE = ROOT / "build" / "mutation"
# modules of the installed package wriggle: "orchestrator.x" is python/orchestrator/x.py, "x" python/wriggle/x.py
MODULES = ["orchestrator.master", "orchestrator.plan", "orchestrator.observers", "orchestrator.sweep",
           "orchestrator.ssp", "analysis"]
# the tests that exercise these modules (mutmut runs, per mutant, those of them that reach the
# mutated function); the slow cross-tool and README tests are left to the full suite
TESTS = ["tests/robot/test_analysis.py", "tests/engine", "tests/fmi/test_time_grid.py", "tests/robot/test_sweep_rows.py",
         "tests/cli/test_cli_surface.py", "tests/hostile", "tests/robot/test_heading.py"]


def source(module):
    """The tree's file of a module name of MODULES."""
    head, _, name = module.rpartition(".")
    return ROOT / "python" / (head or "wriggle") / f"{name}.py"


def staged(module):
    """The module's path in the staged package (src/wriggle/...)."""
    return "src/wriggle/" + module.replace(".", "/") + ".py"
EQUIVALENTS = ROOT / "tools" / "equivalent_mutants.txt"
# Lines not mutated: the wording of error messages (tests check the names and values a message
# carries, by fragment, not its prose; mutmut's "XX" + text + "XX" keeps every fragment) and
# the string-only continuation lines of those messages.
NOT_MUTATED = [r"raise \w*Error\(", r"^\s*f?\"[^\"]*\"[\s),]*$"]
STATUS = {1: "killed", 3: "killed", 0: "survived", 5: "no tests", 33: "no tests", 34: "skipped", 36: "timeout",
          24: "timeout", -24: "timeout", 152: "timeout", 255: "timeout", -11: "segfault", -9: "segfault",
          None: "not checked"}


def stage(modules, fresh):
    """build/mutation as mutmut's project: src/wriggle, tests/, conftest.py, pyproject.toml."""
    import wriggle

    installed = Path(wriggle.__file__).resolve().parent
    if fresh and STAGE.exists():
        shutil.rmtree(STAGE)
    src = STAGE / "src" / "wriggle"
    if not src.exists():
        shutil.copytree(installed, src, ignore=shutil.ignore_patterns("__pycache__"))
    # the compiled parts and the FMUs as installed now (a kept stage may hold an older build),
    # in the staged package and in mutmut's copy of it
    for dest in (src, STAGE / "mutants" / "src" / "wriggle"):
        if not dest.exists():
            continue
        for f in installed.rglob("*"):
            rel = f.relative_to(installed)
            if f.is_file() and f.suffix != ".py" and "__pycache__" not in rel.parts and not f.name.endswith(
                    (".meta", ".spans")):
                (dest / rel).parent.mkdir(parents=True, exist_ok=True)
                shutil.copy2(f, dest / rel)
    for f in (ROOT / "python" / "wriggle").rglob("*.py"):  # this tree's sources, whatever was installed
        (src / f.relative_to(ROOT / "python" / "wriggle")).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(f, src / f.relative_to(ROOT / "python" / "wriggle"))
    for f in (ROOT / "python" / "orchestrator").glob("*.py"):
        shutil.copy2(f, src / "orchestrator" / f.name)
    if (STAGE / "tests").exists():
        shutil.rmtree(STAGE / "tests")
    shutil.copytree(ROOT / "tests", STAGE / "tests", ignore=shutil.ignore_patterns("__pycache__", "sanitize"))
    shutil.copy2(ROOT / "conftest.py", STAGE / "conftest.py")
    only = ", ".join(f'"{staged(m)}"' for m in modules)
    tests = ", ".join(f'"{t}"' for t in TESTS)
    (STAGE / "pyproject.toml").write_text(
        "[tool.mutmut]\n"
        'source_paths = ["src/wriggle"]\n'
        f"only_mutate = [{only}]\n"
        f"pytest_add_cli_args_test_selection = [{tests}]\n"
        # Dask's cluster does not survive mutmut's fork per mutant; the pool and serial paths are
        # the same code (serial = pool = Dask is tested by the full suite). Stopping a process
        # pool is not reliable inside mutmut's forked runner (a worker outlived the stop there,
        # never in the suite), so that test runs in the full suite only.
        'pytest_add_cli_args = ["-p", "no:cacheprovider", "-q", "-x", "-k", "not dask and not stopping_a_pool"]\n'
        f"do_not_mutate_patterns = {json.dumps(NOT_MUTATED)}\n"
        # a mutant that makes the loop hang is a kill by timeout: 3x the tests' own time, not 15x
        "timeout_multiplier = 3.0\n"
        "timeout_constant = 5.0\n")


def mutmut(*args, log=None):
    cmd = [sys.executable, "-m", "mutmut", *args]
    if log is None:
        return subprocess.run(cmd, cwd=STAGE, capture_output=True, text=True)
    with open(log, "w") as f:
        return subprocess.run(cmd, cwd=STAGE, stdout=f, stderr=subprocess.STDOUT, text=True)


def outcomes(modules):
    """{mutant name: status} from mutmut's .meta files of the chosen modules."""
    out = {}
    for m in modules:
        meta = STAGE / "mutants" / (staged(m) + ".meta")
        if not meta.exists():
            continue
        try:
            data = json.loads(meta.read_text())
        except ValueError:  # cut by a kill while mutmut wrote it: that module's results are lost
            print(f"warning: {meta} is not readable JSON (cut while written?); its mutants count as not "
                  f"checked", file=sys.stderr)
            continue
        for name, code in data.get("exit_code_by_key", {}).items():
            out[name] = STATUS.get(code, "suspicious")
    return out


def change(name):
    """The mutant's change: the - and + lines of mutmut show."""
    p = mutmut("show", name)
    lines = [ln for ln in p.stdout.splitlines() if ln[:1] in "-+" and not ln.startswith(("---", "+++"))]
    return [re.sub(r"\s+", " ", ln).strip() for ln in lines]


def read_equivalents():
    """{name: (change lines, reason)} from tools/equivalent_mutants.txt."""
    out = {}
    if not EQUIVALENTS.exists():
        return out
    for block in re.split(r"\n\s*\n", EQUIVALENTS.read_text()):
        lines = [ln for ln in block.strip().splitlines() if ln.strip() and not ln.startswith("#")]
        if not lines:
            continue
        name = lines[0].strip()
        diff = [re.sub(r"\s+", " ", ln.strip()).strip() for ln in lines[1:] if ln.strip()[:1] in "-+"]
        why = " ".join(ln.strip()[4:].strip() for ln in lines[1:] if ln.strip().startswith("why:"))
        out[name] = (diff, why)
    return out


def module_of(name):
    return name.split(".")[2] if name.count(".") >= 3 else "?"


def report(modules, seconds, path):
    res = outcomes(modules)
    eq = read_equivalents()
    from concurrent.futures import ThreadPoolExecutor

    open_names = [n for n, st in res.items() if st not in ("killed", "timeout", "segfault", "not checked", "skipped")
                  and st != "no tests"]
    with ThreadPoolExecutor(4) as pool:  # mutmut show is a process each
        diffs = dict(zip(open_names, pool.map(change, open_names)))
    rows, survivors, equivalent, stale = {}, [], [], []
    for name, status in sorted(res.items()):
        mod = module_of(name)
        r = rows.setdefault(mod, {"mutants": 0, "killed": 0, "equivalent": 0, "survived": 0, "unchecked": 0})
        r["mutants"] += 1
        if status in ("not checked", "skipped"):  # the run was stopped before it reached them
            r["unchecked"] += 1
            continue
        if status in ("killed", "timeout", "segfault"):
            r["killed"] += 1
            continue
        diff = diffs.get(name, [])  # a mutant no test reaches: its function is listed, not its diff
        if name in eq:
            if eq[name][0] == diff:
                r["equivalent"] += 1
                equivalent.append((name, diff, eq[name][1]))
                continue
            stale.append(name)
        r["survived"] += 1
        survivors.append((name, status, diff))
    total = {k: sum(r[k] for r in rows.values()) for k in ("mutants", "killed", "equivalent", "survived", "unchecked")}

    def score(r):  # over the mutants checked
        n = r["mutants"] - r["unchecked"] - r["equivalent"]
        return 100.0 * r["killed"] / n if n else float("nan")

    lines = ["# Mutation testing of the Python (mutmut)", "",
             f"Written by `python tools/mutate_python.py` (`make mutate`) in {seconds:.0f} s: mutmut "
             f"{_version()} over `wriggle`'s {', '.join(modules)}, each mutant against the tests "
             f"that reach its function among {', '.join(t.split('/')[-1] for t in TESTS)}. Score: killed / "
             "(mutants - equivalent); a mutant no selected test reaches ('no tests') counts as a survivor. "
             "Equivalents are argued in `tools/equivalent_mutants.txt`. Not mutated: the wording of error "
             "messages (lines matching " + ", ".join(f"`{p}`" for p in NOT_MUTATED) + "); the tests check the names "
             "and values a message carries, which mutmut's string mutant keeps.", "",
             "| module | mutants | not yet checked | killed | equivalent | survived | score of the checked |",
             "|---|---|---|---|---|---|---|"]
    for mod, r in sorted(rows.items()):
        lines.append(f"| {mod} | {r['mutants']} | {r['unchecked']} | {r['killed']} | {r['equivalent']} | "
                     f"{r['survived']} | {score(r):.1f} % |")
    lines.append(f"| all | {total['mutants']} | {total['unchecked']} | {total['killed']} | {total['equivalent']} | "
                 f"{total['survived']} | {score(total):.1f} % |")
    if stale:
        lines += ["", f"Stale arguments (the code changed under them; re-examine): {', '.join(stale)}"]
    untested = sorted({n.rsplit("__mutmut_", 1)[0] for n, st, _ in survivors if st == "no tests"})
    lines += ["", f"## Functions no selected test reaches ({len(untested)}; their "
              f"{sum(st == 'no tests' for _, st, _ in survivors)} mutants count as survivors)", ""]
    lines += [f"- `{n}`" for n in untested]
    reached = [x for x in survivors if x[1] != "no tests"]
    lines += ["", f"## Survivors ({len(reached)})", ""]
    for name, status, diff in reached:
        lines.append(f"- `{name}` ({status}): " + " / ".join(f"`{d}`" for d in diff))
    lines += ["", f"## Equivalent ({len(equivalent)})", ""]
    for name, diff, why in equivalent:
        lines.append(f"- `{name}`: " + " / ".join(f"`{d}`" for d in diff) + f": {why}")
    Path(path).write_text("\n".join(lines) + "\n")
    return total, score(total), survivors


def _version():
    try:
        from importlib.metadata import version

        return version("mutmut")
    except Exception:  # pragma: no cover
        return "?"


def main(argv=None):
    """Stages, runs mutmut, writes the results file; exit 1 below --min-score."""
    ap = argparse.ArgumentParser(prog="tools/mutate_python.py", description=__doc__.split("\n")[0])
    ap.add_argument("--modules", default=",".join(MODULES), help="modules to mutate (default: %(default)s)")
    ap.add_argument("--resume", action="store_true", help="keep mutmut's earlier results (it re-tests what changed)")
    ap.add_argument("--report-only", action="store_true", help="write the results file from the last run")
    ap.add_argument("--retest-survivors", action="store_true",
                    help="stage this tree's code and tests over the last run and test again only its survivors "
                         "(and the mutants no test reached, or not yet checked): after tests were added for them")
    ap.add_argument("--workers", type=int, default=2, help="mutants tested at once (default: %(default)s)")
    ap.add_argument("--min-score", type=float, default=90.0, help="exit 1 below this score in %% (default: 90)")
    ap.add_argument("--out", default=str(ROOT / "docs" / "generated" / "mutation" / "MUTATION_PYTHON.md"), help="results file")
    args = ap.parse_args(argv)
    modules = [m.strip() for m in args.modules.split(",") if m.strip()]
    unknown = [m for m in modules if not source(m).exists()]
    if unknown:
        ap.error(f"no module {', '.join(unknown)} (orchestrator.x: python/orchestrator/x.py; x: python/wriggle/x.py)")
    t0 = time.perf_counter()
    if args.retest_survivors:
        names = [n for n, st in outcomes(modules).items() if st in ("survived", "no tests", "suspicious", "not checked")]
        stage(modules, fresh=False)
        print(f"mutmut: testing the {len(names)} survivors and unchecked mutants of the last run "
              f"(log: {STAGE / 'mutmut.log'}) ...", flush=True)
        p = mutmut("run", "--max-children", str(args.workers), *names, log=STAGE / "mutmut.log")
        if p.returncode not in (0, 1):
            print(f"mutmut failed (exit {p.returncode}); see {STAGE / 'mutmut.log'}", file=sys.stderr)
            return 2
    elif not args.report_only:
        stage(modules, fresh=not args.resume)
        print(f"mutmut over {', '.join(modules)} in {STAGE} (log: {STAGE / 'mutmut.log'}) ...", flush=True)
        p = mutmut("run", "--max-children", str(args.workers), log=STAGE / "mutmut.log")
        if p.returncode not in (0, 1):
            print(f"mutmut failed (exit {p.returncode}); see {STAGE / 'mutmut.log'}", file=sys.stderr)
            return 2
    total, score, survivors = report(modules, time.perf_counter() - t0, args.out)
    print(f"{total['mutants']} mutants ({total['unchecked']} not yet checked): {total['killed']} killed, "
          f"{total['equivalent']} equivalent, {total['survived']} survived: score {score:.1f} % of the checked "
          f"-> {args.out}")
    for name, status, diff in survivors[:20]:
        print(f"  {status}: {name}: {' / '.join(diff)}")
    if len(survivors) > 20:
        print(f"  ... and {len(survivors) - 20} more in {args.out}")
    return 0 if score >= args.min_score and not total["unchecked"] else 1


if __name__ == "__main__":
    sys.exit(main())
