"""Stages an FMU's sources/ folder: what an importer needs to compile the FMU's binary on its own
platform, and what this build compiles the shipped binaries from (so sources/ cannot be missing
a file: the binaries of every platform are built from exactly it).

    python stage_sources.py --out DIR --compiler CXX --eigen EIGEN_INCLUDE --fmi FMI_HEADERS
                            [-I DIR ...] SOURCE.cpp ...

Into DIR, flat: the sources, every project header they include (found with the compiler's -MM,
so a header no source includes is not shipped), the FMI 2.0 headers, and Eigen's headers whole
(under DIR/Eigen, as Eigen includes itself by relative paths; whole, because another compiler or
platform takes other branches of Eigen than the ones this one took). Refuses two different files
that would land on one name. Writes DIR/README.md: how to build. Exits non-zero with one line on
any failure.
"""
from __future__ import annotations

import argparse
import filecmp
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

HEADERS = {"2": ["fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h"],
           "3": ["fmi3Functions.h", "fmi3FunctionTypes.h", "fmi3PlatformTypes.h"]}

BUILD_DESCRIPTION = """<?xml version="1.0" encoding="UTF-8"?>
<fmiBuildDescription fmiVersion="3.0">
  <BuildConfiguration modelIdentifier="{name}" description="one shared library from these C++17 sources; sources/ is the include path">
    <SourceFileSet language="C++17">
{files}
    </SourceFileSet>
  </BuildConfiguration>
</fmiBuildDescription>
"""

README = """# Building {name} from these sources

Every file the FMU's binaries are compiled from is here, flat (Eigen {eigen_note} under Eigen/):
the model, its variable table, the FMI glue of wriggle's fmus/common, the FMI {version} headers
and Eigen's headers. The shipped binaries were compiled from exactly this folder.

C++17, one shared library from the listed sources, with this folder as the include path:

    c++ -std=c++17 -O2 -ffp-contract=off -fPIC -shared -fvisibility=hidden -I. {sources} -o {name}.so

(on Windows, {name}.dll; MSVC: `cl /std:c++17 /O2 /fp:precise /LD /I. {sources}`). The sources
are also listed in {listing}, so fmpy builds them: `python -m fmpy compile {name}.fmu`.

`-ffp-contract=off` (no fused multiply-add) keeps the results bit for bit equal to the shipped
binaries' on x86_64. Eigen is licensed under the MPL 2.0 (its headers say so); the FMI headers
under the 2-clause BSD licence (theirs say so); the rest under the project's licence.
"""


def dependencies(compiler, includes, sources):
    """Every file the sources include, by the compiler's -MM (system headers excluded)."""
    cmd = [compiler, "-std=c++17", "-MM", *[f"-I{d}" for d in includes], *map(str, sources)]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        raise SystemExit(f"stage_sources: {shlex.join(cmd[:3])} ... failed: {p.stderr.strip().splitlines()[0]}")
    text = p.stdout.replace("\\\n", " ")
    out = []
    for rule in text.splitlines():
        if ":" in rule:
            out += rule.split(":", 1)[1].split()
    return [Path(f).resolve() for f in out]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True, type=Path)
    ap.add_argument("--name", required=True, help="the FMU's model identifier")
    ap.add_argument("--compiler", required=True)
    ap.add_argument("--eigen", required=True, type=Path, help="the folder that holds Eigen/")
    ap.add_argument("--fmi", required=True, type=Path, help="the folder that holds the FMI headers")
    ap.add_argument("--fmi-version", choices=sorted(HEADERS), default="2")
    ap.add_argument("-I", dest="includes", action="append", default=[], type=Path)
    ap.add_argument("sources", nargs="+", type=Path)
    args = ap.parse_args(argv)

    eigen = (args.eigen / "Eigen").resolve()
    if not (eigen / "Core").is_file():
        raise SystemExit(f"stage_sources: no Eigen/Core in {args.eigen}")
    headers = HEADERS[args.fmi_version]
    for h in headers:
        if not (args.fmi / h).is_file():
            raise SystemExit(f"stage_sources: no {h} in {args.fmi}")
    sources = [s.resolve() for s in args.sources]
    deps = dependencies(args.compiler, [*args.includes, args.eigen, args.fmi], sources)
    ours = {}
    for f in [*sources, *deps, *[(args.fmi / h).resolve() for h in headers]]:
        if eigen in f.parents:
            continue
        seen = ours.setdefault(f.name, f)
        if seen != f and not filecmp.cmp(seen, f, shallow=False):
            raise SystemExit(f"stage_sources: {seen} and {f} would both be sources/{f.name}")

    if args.out.exists():
        shutil.rmtree(args.out)
    args.out.mkdir(parents=True)
    for name, f in sorted(ours.items()):
        shutil.copyfile(f, args.out / name)
    shutil.copytree(eigen, args.out / "Eigen")
    names = " ".join(s.name for s in sources)
    listing = ("modelDescription.xml (`CoSimulation/SourceFiles`)" if args.fmi_version == "2"
               else "buildDescription.xml beside this file")
    (args.out / "README.md").write_text(README.format(name=args.name, sources=names, eigen_note="3's headers, whole,",
                                                      version=f"{args.fmi_version}.0", listing=listing))
    if args.fmi_version == "3":
        files = "\n".join(f'      <SourceFile name="{s.name}"/>' for s in sources)
        (args.out / "buildDescription.xml").write_text(BUILD_DESCRIPTION.format(name=args.name, files=files))
    return 0


if __name__ == "__main__":
    sys.exit(main())
