"""The variable lists of the FMU READMEs, generated from the FMUs' variable tables (through the
built modelDescription.xml, which the build writes from them), and the README's systems table,
generated from the catalogue (wriggle.catalogue), so that they cannot drift.

    python tools/fmu_docs.py           rewrite the generated blocks of fmus/*/README.md and README.md
    python tools/fmu_docs.py --check   exit 1 naming every README whose block is out of date

A block sits between ``<!-- BEGIN variables <Model> ... -->`` and ``<!-- END variables <Model> -->``
and is replaced whole. Run it after ``make install`` when a variable table changes; the test
tests/fmi/test_fmu_docs.py fails until then.
"""
from __future__ import annotations

import argparse
import math
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
UNIT_TEXT = {"N.m": "N m", "kg.m2": "kg m^2", "m/s2": "m/s^2", "rad/s2": "rad/s^2", "N.m.s/rad": "N m s/rad",
             "N.s/m": "N s/m", "N.m/rad": "N m/rad", "N.m/rad2": "N m/rad^2", "1/s2": "1/s^2", "kg/m3": "kg/m^3"}


def _number(x):
    x = float(x)
    if x.is_integer() and abs(x) < 1e6:
        return str(int(x))
    return f"{x:.6g}"


def _cell(text):
    return str(text).replace("|", "\\|").replace("\n", " ")


def block(model):
    """The markdown block of one model's variables, from its installed FMU."""
    from fmpy import read_model_description

    import wriggle
    from wriggle.orchestrator.system import read_choices
    from wriggle.orchestrator.units import variable_unit

    path = wriggle.fmu_path(model)
    md = read_model_description(str(path), validate=False)
    choices = read_choices(path)
    deps = {}
    for unknown in md.outputs:
        deps[unknown.variable.name] = [d.name for d in (unknown.dependencies or [])]

    def unit(v):
        u = variable_unit(v) if v.type == "Real" else ""
        return UNIT_TEXT.get(u, u) if u else ("1" if v.type == "Real" else "")

    def value_range(v):
        if v.name in choices:
            return ", ".join(f"{n} = {k}" for k, n in sorted((n, k) for k, n in choices[v.name].items()))
        if v.type == "Boolean":
            return "false, true"
        lo = None if v.min is None or not math.isfinite(float(v.min)) else _number(v.min)
        hi = None if v.max is None or not math.isfinite(float(v.max)) else _number(v.max)
        if lo is None and hi is None:
            return ""
        return f"{lo if lo is not None else '-inf'} .. {hi if hi is not None else 'inf'}"

    def start(v):
        if v.start is None:
            return ""
        if v.name in choices:
            names = {k: n for n, k in choices[v.name].items()}
            return f"{int(float(v.start))} ({names.get(int(float(v.start)), '?')})"
        return v.start if v.type == "Boolean" else _number(v.start)

    ins = [v for v in md.modelVariables if v.causality == "input"]
    outs = [v for v in md.modelVariables if v.causality == "output"]
    pars = [v for v in md.modelVariables if v.causality == "parameter"]
    lines = [f"<!-- BEGIN variables {model}: generated from the variable table; do not edit -->",
             f"**{model}** ({md.modelName} {md.version}, FMI {md.fmiVersion} co-simulation): {len(ins)} inputs, "
             f"{len(outs)} outputs, {len(pars)} parameters. SI units; a range is what the FMU accepts (anything "
             f"else is refused with fmi2Error and a logged message).", ""]
    if ins:
        lines += [f"Inputs of {model}:", "", "| name | type | unit | start | range | description |",
                  "|---|---|---|---|---|---|"]
        lines += [f"| `{v.name}` | {v.type} | {unit(v)} | {start(v)} | {value_range(v)} | {_cell(v.description or '')} |"
                  for v in ins]
        lines.append("")
    if outs:
        fed = any(deps.get(v.name) for v in outs)
        head = "| name | type | unit | description |" + (" depends within a step on |" if fed else "")
        lines += [f"Outputs of {model}:", "", head, "|---|---|---|---|" + ("---|" if fed else "")]
        for v in outs:
            row = f"| `{v.name}` | {v.type} | {unit(v)} | {_cell(v.description or '')} |"
            if fed:
                row += f" {', '.join(f'`{d}`' for d in deps.get(v.name, [])) or 'nothing (state only)'} |"
            lines.append(row)
        lines.append("")
    if pars:
        lines += [f"Parameters of {model} (the source of each value in brackets):", "",
                  "| name | type | unit | start | range | variability | description |", "|---|---|---|---|---|---|---|"]
        lines += [f"| `{v.name}` | {v.type} | {unit(v)} | {start(v)} | {value_range(v)} | {v.variability} | "
                  f"{_cell(v.description or '')} |" for v in pars]
        lines.append("")
    lines.append(f"<!-- END variables {model} -->")
    return "\n".join(lines)


def update(text, model):
    """The README text with the block of ``model`` replaced; ValueError if it has no block."""
    pattern = re.compile(rf"<!-- BEGIN variables {model}[:\s].*?<!-- END variables {model} -->", re.S)
    if not pattern.search(text):
        raise ValueError(f"no <!-- BEGIN variables {model} ... --> block")
    return pattern.sub(lambda m: block(model), text, count=1)


def main(argv=None):
    """Rewrites (or with --check, checks) the generated blocks; returns the exit code."""
    ap = argparse.ArgumentParser(prog="tools/fmu_docs.py", description=__doc__.split("\n")[0])
    ap.add_argument("--check", action="store_true", help="report out-of-date READMEs instead of writing them")
    args = ap.parse_args(argv)
    from wriggle.registry import ENTRIES

    readmes = {}  # folder -> its models, from fmus/registry.json
    for e in ENTRIES:
        readmes.setdefault(e.folder, []).append(e.model)
    stale = []
    for folder, models in readmes.items():
        path = ROOT / "fmus" / folder / "README.md"
        text = path.read_text()
        new = text
        for model in models:
            try:
                new = update(new, model)
            except ValueError as exc:
                print(f"{path}: {exc}", file=sys.stderr)
                return 1
        if new != text:
            stale.append(path)
            if not args.check:
                path.write_text(new)
                print(f"rewrote the variables of {path.relative_to(ROOT)}")
    from wriggle import catalogue

    readme = ROOT / "README.md"
    text = readme.read_text()
    new = catalogue.with_table(text)
    if new != text:
        stale.append(readme)
        if not args.check:
            readme.write_text(new)
            print("rewrote the systems table of README.md")
    if args.check and stale:
        print("out of date (python tools/fmu_docs.py rewrites them): "
              + ", ".join(str(p.relative_to(ROOT)) for p in stale), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
