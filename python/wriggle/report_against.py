"""The rows of a reproduction report that moved against another report: each row's value there
and here, with the cause that a pattern of its quantity names. ``wriggle reproduce --against
OLD/report.md --cause 'Fig. 9=...'`` writes them as a section of the new report."""
from __future__ import annotations

import re
from pathlib import Path

from wriggle.errors import WriggleError


def read_rows(path):
    """{quantity: (paper text, model text)} of a report.md's table of quantities (the one whose
    header begins with 'quantity'; the report's other tables are not rows)."""
    try:
        text = Path(path).read_text()
    except OSError as e:
        raise WriggleError(f"--against {path}: cannot read it ({e.strerror or e})") from None
    rows, inside = {}, False
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")] if line.startswith("|") else []
        if cells[:1] == ["quantity"]:
            inside = True
        elif not cells:
            inside = False
        elif inside and len(cells) == 5 and not set(cells[0]) <= set("-"):
            rows.setdefault(cells[0], (cells[1], cells[2]))
    if not rows:
        raise WriggleError(f"--against {path}: no report table in it (the rows of a wriggle reproduce report.md)")
    return rows


def parse_causes(items):
    """[(pattern, cause)] from 'PATTERN=CAUSE' texts; the first pattern a quantity contains names its cause."""
    out = []
    for item in items or ():
        pattern, sep, cause = item.partition("=")
        if not sep or not pattern.strip() or not cause.strip():
            raise WriggleError(f"--cause {item!r}: PATTERN=CAUSE, the pattern a part of the rows' quantity "
                               f"(--cause 'Fig. 9 left turn, flight-robot=the wings' mass whole')")
        out.append((pattern.strip(), cause.strip()))
    return out


NUMBER = re.compile(r"[-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?")
PARENTHESES = re.compile(r"\([^()]*(?:\([^()]*\)[^()]*)*\)")


def _in_parentheses(quantity):
    """A quantity with the numbers inside its parentheses (a run's thrust, its amplitudes) left out,
    so that a row whose measured context moved is still the same row."""
    return PARENTHESES.sub(lambda m: NUMBER.sub("#", m.group(0)), quantity)


def _all_numbers(quantity):
    return NUMBER.sub("#", quantity)


def section(path, rows, causes=()):
    """The report lines comparing ``rows`` ({quantity: model text}) with the report at ``path``:
    a row is the same row there if its quantity is, or is but for the numbers in its parentheses,
    or but for its numbers and no other row is (the numbers that differ are shown with the value
    there)."""
    before = read_rows(path)
    keys = (_in_parentheses, _all_numbers)  # tried in turn where a quantity is not there as it is
    index = [{} for _ in keys]
    for q in before:
        for key, by in zip(keys, index):
            by.setdefault(key(q), []).append(q)
    matched = {}
    for q in rows:
        if q in before:
            matched[q] = q
            continue
        for key, by in zip(keys, index):
            candidates = [c for c in by.get(key(q), []) if c not in rows]
            if len(candidates) == 1:
                matched[q] = candidates[0]
                break
    moved = []
    for q, now in rows.items():
        if q not in matched:
            continue
        old_q = matched[q]
        # the numbers of the quantity that differ there (a run's thrust, amplitudes, distance)
        differ = [a for a, b in zip(NUMBER.findall(old_q), NUMBER.findall(q)) if a != b]
        context = [f"(its quantity's {', '.join(differ)})"] if differ else []
        there = before[old_q][1] + (" " + " ".join(context) if context else "")
        if before[old_q][1] != now or context:
            moved.append((q, there, now))
    new = [q for q in rows if q not in matched]
    gone = [q for q in before if q not in matched.values()]

    def cause(q):
        return next((c for p, c in causes if p in q), "-")

    lines = ["", f"## Against {Path(path).name}: the rows that moved", "",
             f"{len(moved)} of the {len(rows)} rows moved against `{path}`; {len(new)} rows are new here and "
             f"{len(gone)} of its rows are not here.", "",
             "| quantity | there | here | cause |", "|---|---|---|---|"]
    lines += [f"| {q} | {a} | {b} | {cause(q)} |" for q, a, b in moved]
    if new:
        lines += ["", "New here: " + "; ".join(new) + "."]
    if gone:
        lines += ["", "Not here: " + "; ".join(gone) + "."]
    return lines
