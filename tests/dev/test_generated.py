"""The generated files are where docs/generated/README.md says, each naming the command that
wrote it; the calibration header is the calibration's writer's own output; and a shipped
command writes into the source tree only when asked."""
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
GENERATED = ROOT / "docs" / "generated"


def listed():
    """{path relative to docs/generated: the command in its row} of the README's first table."""
    rows = re.findall(r"^\| `([^`]+)`[^|]*\| `([^`]+)`", (GENERATED / "README.md").read_text(), re.M)
    return {path: command for path, command in rows if not path.startswith(("fmus/", "the ", "tests/"))}


def test_every_generated_file_is_listed_and_every_listed_one_exists():
    files = [p.relative_to(GENERATED).as_posix() for p in GENERATED.rglob("*") if p.is_file() and p.name != "README.md"]
    rows = listed()
    assert rows and all((GENERATED / path).is_file() for path in rows), rows
    folders = {path.split("/")[0] + "/" for path in rows if path.startswith("reproduce/")}
    unlisted = [f for f in files if f not in rows and not any(f.startswith(d) for d in folders)]
    assert not unlisted, f"files in docs/generated that its README does not list: {unlisted}"


def test_each_generated_text_names_its_command_at_its_top():
    for path, command in listed().items():
        head = "\n".join((GENERATED / path).read_text().splitlines()[:6])
        words = command.replace(".venv/bin/python ", "").split()
        assert words[0] in head and "Written by" in head or f"`{command}" in head or " ".join(words[:2]) in head, path


def test_the_calibration_header_is_its_writers_output():
    """calibration.hpp is what calibrate.write_header writes for the constants it holds: parsed
    back and written again, the same text (so the file is the command's, not a hand edit)."""
    import tempfile

    from wriggle import calibrate

    text = (ROOT / "fmus" / "wing_aero" / "calibration.hpp").read_text()
    const = dict(re.findall(r"constexpr double (\w+) = ([^;]+);", text))
    names = {"kAlphaL": "alpha_l", "kBetaL": "beta_l", "kAlpha1": "alpha_1", "kBeta1": "beta_1", "kAlpha2": "alpha_2",
             "kBeta2": "beta_2"}
    damping = {k[3:]: float(v) for k, v in const.items() if k.startswith("kD_")}
    command = re.search(r"Written by `([^`]+)`", text).group(1)
    assert command == "wriggle calibrate --write-source fmus/wing_aero"
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "calibration.hpp"
        calibrate.write_header(out, float(const["kHingeStiffnessDefault"]), float(const["kPhi0"]),
                               {v: float(const[k]) for k, v in names.items()}, command,
                               float(const["kYawDampingFlapping"]), damping)
        assert out.read_text() == text


def test_calibrate_writes_into_the_source_tree_only_when_asked():
    from wriggle.cli import build_parser

    args = build_parser().parse_args(["calibrate"])
    assert args.out == "results/calibration" and args.write_source is None
    args = build_parser().parse_args(["calibrate", "--write-source", "fmus/wing_aero"])
    assert args.write_source == "fmus/wing_aero"
