"""The FMUs' documentation: the variable lists in the READMEs are the variable tables' (they
cannot drift), and the documentation inside each .fmu stands alone: it names no file that
the .fmu does not carry."""
import importlib.util
import re
import zipfile
from pathlib import Path

import pytest

import wriggle

ROOT = Path(__file__).resolve().parents[2]


def _tool():
    spec = importlib.util.spec_from_file_location("fmu_docs", ROOT / "tools" / "fmu_docs.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_the_readmes_variable_lists_are_the_variable_tables(capsys):
    tool = _tool()
    assert tool.main(["--check"]) == 0, capsys.readouterr().err
    # and the check looks: a README whose block lacks a variable fails it
    text = (ROOT / "fmus/rigid_body/README.md").read_text()
    assert "| `yaw_damping` |" in text and "| `disturbance_bias_x` |" in text
    stale = text.replace("| `yaw_damping` |", "| `yaw_dampin` |")
    assert tool.update(stale, "RigidBody") == text


def test_every_variable_of_every_fmu_is_in_its_readme():
    from fmpy import read_model_description

    _tool()
    from wriggle.registry import ENTRIES

    readmes = {}
    for e in ENTRIES:
        readmes.setdefault(e.folder, []).append(e.model)
    for folder, models in readmes.items():
        text = (ROOT / "fmus" / folder / "README.md").read_text()
        for model in models:
            md = read_model_description(str(wriggle.fmu_path(model)), validate=False)
            missing = [v.name for v in md.modelVariables if f"| `{v.name}` |" not in text]
            assert not missing, f"{folder}/README.md lacks {model}'s {', '.join(missing)}"


# a file name as documentation mentions one: a path or name with one of these extensions
FILE = re.compile(r"(?<![\w/.-])((?:[\w.-]+/)*[\w-]+\.(?:md|hpp|cpp|h|py|csv|txt|json|cmake|in))\b")


@pytest.mark.parametrize("model", wriggle.available_fmus())
def test_the_documentation_in_the_fmu_stands_alone(model):
    with zipfile.ZipFile(wriggle.fmu_path(model)) as z:
        names = set(z.namelist())
        docs = {n: z.read(n).decode() for n in names if n.startswith("documentation/")}
    assert "documentation/README.md" in docs and "documentation/index.html" in docs
    readme = docs["documentation/README.md"]
    assert "source-tree" not in readme and "BEGIN variables" in readme
    for name, text in docs.items():
        if not name.endswith((".md", ".html")):
            continue
        for ref in FILE.findall(text):
            assert f"documentation/{ref}" in names, f"{model}: {name} refers to {ref}, which the FMU does not carry"
        for word in ("PHYSICS.md", "shared/", "tests/", "python -m pytest"):
            assert word not in text, f"{model}: {name} mentions {word!r}, which is not in the FMU"
