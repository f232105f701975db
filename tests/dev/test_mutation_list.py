"""The curated mutants of tools/mutate.py follow the code: each one's original text occurs
exactly once in its file (so applying it changes exactly one place), the change is a change,
and the tests it names exist. `make mutate` refuses a stale list only when it is run, which is
not on CI's path; this check is."""
import importlib.util
import shlex
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("mutate", ROOT / "tools" / "mutate.py")
mutate = importlib.util.module_from_spec(spec)
spec.loader.exec_module(mutate)


def test_mutant_ids_are_unique():
    ids = [m[0] for m in mutate.MUTANTS]
    assert len(ids) == len(set(ids)) and len(ids) >= 50


@pytest.mark.parametrize("mid,rel,old,new,what,tests", mutate.MUTANTS, ids=[m[0] for m in mutate.MUTANTS])
def test_each_mutant_still_matches_its_code_and_names_real_tests(mid, rel, old, new, what, tests):
    text = (ROOT / rel).read_text()
    assert text.count(old) == 1, f"{mid}: its original text occurs {text.count(old)} times in {rel}"
    assert new != old and text.replace(old, new) != text
    paths = [t for t in tests if not t.startswith("-") and (not tests.index(t) or tests[tests.index(t) - 1] != "-k")]
    assert paths, f"{mid} names no test file or folder: {shlex.join(tests)}"
    for p in paths:
        assert (ROOT / p.split("::")[0]).exists(), f"{mid}: {p} does not exist"
    assert what.strip()
