"""Prints pyproject.toml's [build-system] requires, one per line: the build requirements, listed
once, that make installs into the venv before building without isolation."""
import re
import sys
from pathlib import Path

text = (Path(__file__).resolve().parent.parent / "pyproject.toml").read_text()
try:
    import tomllib

    requires = tomllib.loads(text)["build-system"]["requires"]
except ImportError:  # Python < 3.11: the one list, read as written
    block = re.search(r"\[build-system\][^\[]*?requires\s*=\s*\[(.*?)\]", text, re.S).group(1)
    requires = re.findall(r'"([^"]+)"', block)
sys.stdout.write("\n".join(requires) + "\n")
