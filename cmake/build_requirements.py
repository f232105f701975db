"""Prints requirements listed once in pyproject.toml, one per line: the [build-system] requires
(no argument), which make installs into the venv before building without isolation, or an
optional dependency group (--extra NAME: the [test] extras that make test installs)."""
import re
import sys
from pathlib import Path

text = (Path(__file__).resolve().parent.parent / "pyproject.toml").read_text()
extra = sys.argv[2] if len(sys.argv) == 3 and sys.argv[1] == "--extra" else None
if len(sys.argv) not in (1, 3) or (len(sys.argv) == 3 and extra is None):
    sys.exit("usage: build_requirements.py [--extra NAME]")
try:
    import tomllib

    data = tomllib.loads(text)
    requires = data["project"]["optional-dependencies"][extra] if extra else data["build-system"]["requires"]
except ImportError:  # Python < 3.11: the one list, read as written
    pattern = (rf"^{re.escape(extra)}\s*=\s*\[(.*?)\]\s*(?:#.*)?$" if extra
               else r"\[build-system\][^\[]*?requires\s*=\s*\[(.*?)\]\s*(?:#.*)?$")
    block = re.search(pattern, text, re.S | re.M).group(1)
    requires = re.findall(r'"([^"]+)"', block)
sys.stdout.write("\n".join(requires) + "\n")
