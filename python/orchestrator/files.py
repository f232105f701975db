"""What the orchestrator reads and writes, and the limits it holds files to.

- ``extract``: unpacks a zip (an .ssp, an .fmu) into a folder, refusing members that would land
  outside it, and bounded: at most ``LIMITS.extract_bytes`` uncompressed bytes and
  ``LIMITS.members`` members, counted while inflating (a header may lie about its sizes).
- ``temporary_folder``: a folder under the system's temporary directory that is removed when
  its owner is done with it, when the process exits (also after SIGINT or SIGTERM, which the
  command line turns into a normal exit) and on error.
- ``ResultFile``: a results file written beside its final name and renamed into place when
  complete; on a failure or an interrupt the rows so far stay, in ``<stem>.partial<suffix>``.
  Two runs writing the same path therefore never leave a file with rows of both.
- ``default_name``: a file name from a system's name (which comes from a file, so it must not
  decide where anything is written).
- ``check_output``: an output path must not be one of the run's inputs.
- ``read_signal``: a signal in time from a CSV file, for the master's inputs.
"""
from __future__ import annotations

import os
import re
import shutil
import stat
import tempfile
import zipfile
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path, PurePosixPath

from .errors import CosimError


class FileLimitError(CosimError):
    """A file breaks one of the limits (too large, too many members, a path escaping)."""


@dataclass
class Limits:
    extract_bytes: int = 2 << 30   # uncompressed bytes per archive (2 GiB)
    members: int = 10000           # members per archive


LIMITS = Limits()

_SIZE = re.compile(r"^\s*([0-9]*\.?[0-9]+(?:[eE][+-]?[0-9]+)?)\s*([kKMGT]i?B?|B)?\s*$")
_UNITS = {"": 1, "B": 1, "k": 1e3, "K": 1e3, "M": 1e6, "G": 1e9, "T": 1e12,
          "Ki": 1 << 10, "Mi": 1 << 20, "Gi": 1 << 30, "Ti": 1 << 40}


def parse_size(text):
    """'500MB', '2GiB', '1e9' -> bytes (int)."""
    m = _SIZE.match(str(text))
    if not m:
        raise ValueError(f"{text!r} is not a size (bytes, or with a unit: 500MB, 2GiB)")
    unit = (m.group(2) or "").rstrip("B")
    return int(float(m.group(1)) * _UNITS[unit])


def _human(n):
    for unit, f in (("GiB", 1 << 30), ("MiB", 1 << 20), ("KiB", 1 << 10)):
        if n >= f:
            return f"{n / f:.3g} {unit}"
    return f"{n} bytes"


# ---------------------------------------------------------------- extraction

# What running an FMU does not need: its sources (to build it elsewhere) and its documentation.
# Left in the archive: extracting the sources (Eigen's headers among them) took 0.1 s per FMU.
NOT_FOR_RUNNING = ("sources/", "documentation/")


def extract(zip_path, dest, what=None, skip=()):
    """Extracts ``zip_path`` into ``dest`` (created), bounded by LIMITS; raises FileLimitError
    naming the file and the limit (and removes what it had written) when one is exceeded.
    ``what`` names the archive in messages (default: its path). Members under a folder of
    ``skip`` (e.g. NOT_FOR_RUNNING) are not extracted, but are checked and counted all the same."""
    what = what or str(zip_path)
    dest = Path(dest)
    root = dest.resolve()
    try:
        z = zipfile.ZipFile(zip_path)
    except (zipfile.BadZipFile, OSError) as exc:
        raise FileLimitError(f"{what}: not a readable zip archive ({exc})") from None
    with z:
        members = z.infolist()
        if len(members) > LIMITS.members:
            raise FileLimitError(f"{what} has {len(members)} members; the limit is {LIMITS.members} "
                                 f"(--max-extract-members raises it)")
        declared = sum(m.file_size for m in members)
        if declared > LIMITS.extract_bytes:
            raise FileLimitError(f"{what} would inflate to {_human(declared)}; the limit is "
                                 f"{_human(LIMITS.extract_bytes)} (--max-extract-size raises it)")
        seen = {}
        for m in members:
            key = m.filename.replace("\\", "/")
            if m.is_dir():
                continue  # (a folder named twice is the same folder)
            if seen.setdefault(key, (m.CRC, m.file_size)) != (m.CRC, m.file_size):
                raise FileLimitError(f"{what}: the member {m.filename!r} is in the archive twice, with different "
                                     f"contents; which of the two a tool reads is undefined: write the archive "
                                     f"with each member once")
        targets = []
        for m in members:
            name = PurePosixPath(m.filename.replace("\\", "/"))
            if name.is_absolute() or ".." in name.parts or re.match(r"^[A-Za-z]:", m.filename):
                raise FileLimitError(f"{what}: member {m.filename!r} would be extracted outside the target folder")
            # (not absolute, no "..", and no links among the members: so the target is inside root
            # and the path's parts need no resolving)
            target = root.joinpath(*name.parts) if name.parts else root
            if stat.S_ISLNK(m.external_attr >> 16):
                raise FileLimitError(f"{what}: member {m.filename!r} is a symbolic link; links are not extracted")
            targets.append((m, target))
        total = 0
        dest.mkdir(parents=True, exist_ok=True)
        try:
            for m, target in targets:
                if skip and m.filename.replace("\\", "/").startswith(tuple(skip)):
                    continue
                if m.is_dir():
                    target.mkdir(parents=True, exist_ok=True)
                    continue
                target.parent.mkdir(parents=True, exist_ok=True)
                with z.open(m) as src, open(target, "wb") as out:
                    while True:
                        chunk = src.read(1 << 20)
                        if not chunk:
                            break
                        total += len(chunk)
                        if total > LIMITS.extract_bytes:  # the header lied about the size
                            raise FileLimitError(f"{what} inflates past {_human(LIMITS.extract_bytes)}, the limit "
                                                 f"(--max-extract-size raises it)")
                        out.write(chunk)
        except FileLimitError:
            shutil.rmtree(dest, ignore_errors=True)
            raise
        except (zipfile.BadZipFile, OSError, EOFError, RuntimeError) as exc:  # CRC errors, encrypted members
            shutil.rmtree(dest, ignore_errors=True)
            raise FileLimitError(f"{what}: cannot be extracted ({exc})") from None
    return dest


# ---------------------------------------------------------------- temporary folders

class temporary_folder(tempfile.TemporaryDirectory):
    """tempfile.TemporaryDirectory with its folder as a Path (``.path``, and what ``with``
    gives): removed by ``cleanup()``, by leaving the ``with`` block, when garbage collected, or
    at interpreter exit, whichever comes first."""

    def __init__(self, prefix="wriggle-", dir=None):
        super().__init__(prefix=prefix, dir=dir)
        self.path = Path(self.name)

    def __enter__(self):
        return self.path


# ---------------------------------------------------------------- outputs

def partial_path(path):
    """Where a results file's rows go when its run did not finish: <stem>.partial<suffix>."""
    path = Path(path)
    return path.with_name(f"{path.stem}.partial{path.suffix}")


_KINDS = ((stat.S_ISDIR, "a folder"), (stat.S_ISLNK, "a symbolic link"), (stat.S_ISFIFO, "a FIFO (named pipe)"),
          (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket"))


def check_replaceable(path, option=None):
    """Refuses a target that exists and is not a regular file (a folder, a symbolic link, a FIFO,
    a device, a socket): only regular files are ever replaced, and a file is written in place of
    nothing else. ``option`` names where the path came from (``--out``)."""
    try:
        mode = os.lstat(path).st_mode
    except (FileNotFoundError, NotADirectoryError):  # (nothing there to replace; a parent that is a
        return                                          # file is the writer's own error)
    except OSError as exc:
        raise FileLimitError(f"{option + ' ' if option else ''}{path}: {exc.strerror}") from None
    if stat.S_ISREG(mode):
        return
    kind = next((k for test, k in _KINDS if test(mode)), "not a regular file")
    raise FileLimitError(f"{option + ' ' if option else ''}{path} is {kind}; only regular files are replaced: give "
                         f"the path of a new or regular file")


def free_name(path):
    """``path`` if nothing is there, else the first of <stem>-2<suffix>, <stem>-3<suffix>, ...
    that is free: for a file that must not replace one this process did not write."""
    path = Path(path)
    if not os.path.lexists(path) or os.path.abspath(path) in WRITTEN:
        return path
    n = 2
    while os.path.lexists(path.with_name(f"{path.stem}-{n}{path.suffix}")):
        n += 1
    return path.with_name(f"{path.stem}-{n}{path.suffix}")


class ResultFile:
    """A results file opened for writing (text): ``.f`` is the stream. It is written to a file
    of this process's own beside the target; ``commit()`` renames it into place, ``abandon()``
    keeps it as the partial file (see partial_path; where a file this process did not write is
    there, the next free name beside it). Returns the final path, as it was given (relative
    paths stay relative). Where it writes is fixed when it opens, so a change of the working
    folder while it is open moves nothing."""

    def __init__(self, path, shown=None):
        self.path = Path(shown if shown is not None else path)  # (as the user gave it, for messages)
        self._abs = Path(os.path.abspath(path))
        check_replaceable(self._abs)
        announce_replacing(self._abs, shown=self.path)
        self._abs.parent.mkdir(parents=True, exist_ok=True)
        self.tmp = self._abs.with_name(f".{self._abs.name}.{os.getpid()}.{id(self):x}.tmp")
        self.f = open(self.tmp, "x", newline="")
        self.final = None

    def commit(self):
        """The file is complete: renames it into place; returns the final path. (A partial file
        of an earlier run stays: it is that run's result.)"""
        if self.final is None:
            self.f.close()
            check_replaceable(self._abs)
            note_replacing(self._abs, shown=self.path)
            os.replace(self.tmp, self._abs)
            self.final = self.path
        return self.final

    def abandon(self):
        """The run did not complete: keeps the rows as <stem>.partial.csv; returns that path."""
        if self.final is None:
            self.f.close()
            target = free_name(partial_path(self._abs))
            WRITTEN.add(str(target))
            os.replace(self.tmp, target)
            self.final = self.path.with_name(target.name)
        return self.final

    def __enter__(self):
        return self

    def __exit__(self, exc_type, *rest):
        if exc_type is None:
            self.commit()
        else:
            self.abandon()


# Files this process has written, and the earlier ones it replaced: a later run never replaces
# an earlier result silently (the command line says which it replaced).
WRITTEN, REPLACED = set(), []


ANNOUNCE = []  # callables told, as a run starts writing, of an earlier file it will replace (the CLI's note)
_ANNOUNCED = set()


def announce_replacing(path, shown=None):
    """Tells the ANNOUNCE callables that ``path`` exists and is about to be replaced (once per
    file and process, and not for a file this process wrote); ``shown``: the path as the user
    gave it, for the message."""
    key = os.path.abspath(path)
    if key not in WRITTEN and key not in _ANNOUNCED and os.path.isfile(key):
        _ANNOUNCED.add(key)
        for tell in ANNOUNCE:
            tell(Path(shown or path))


def note_replacing(path, shown=None):
    """Call before writing ``path``: remembers it, and that it replaced an earlier file if one
    was there that this process did not write (named as ``shown``, if given)."""
    key = os.path.abspath(path)
    if key not in WRITTEN and os.path.exists(key):
        REPLACED.append(Path(shown or path))
    WRITTEN.add(key)


def replaced_note(clear=True):
    """One line naming the earlier files this process replaced ('' if none)."""
    files = list(dict.fromkeys(REPLACED))
    if clear:
        REPLACED.clear()
        WRITTEN.clear()
        _ANNOUNCED.clear()
    if not files:
        return ""
    if len(files) <= 3:
        return f"note: replaced the earlier {', '.join(str(f) for f in files)}"
    folders = sorted({str(f.parent) for f in files})
    return f"note: replaced {len(files)} earlier files in {', '.join(folders)}"


def folder_inside(root, *parts):
    """root/parts..., made where missing; a part that exists as a symbolic link or as anything
    but a folder is refused, so that what is written there stays inside ``root``."""
    folder = Path(root)
    folder.mkdir(parents=True, exist_ok=True)  # (the root is the caller's to name)
    for part in parts:
        if part in ("", ".", "..") or "/" in part or "\\" in part:
            raise FileLimitError(f"{folder}: {part!r} is not a folder name")
        folder = folder / part
        try:
            mode = os.lstat(folder).st_mode
        except FileNotFoundError:
            folder.mkdir()
            continue
        if stat.S_ISLNK(mode):
            raise FileLimitError(f"{folder} is a symbolic link; this layout is written inside {root} only: "
                                 f"remove the link or choose another folder")
        if not stat.S_ISDIR(mode):
            raise FileLimitError(f"{folder} is not a folder; remove it or choose another folder")
    return folder


@contextmanager
def written_beside(path):
    """For a writer that takes a file name (matplotlib, Pillow, ffmpeg): yields a file of this
    process's own beside ``path``; when the block ends without an error it replaces ``path``
    (noting a replaced file), and the temporary file never outlives the block."""
    shown, path = Path(path), Path(os.path.abspath(path))
    check_replaceable(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.stem}.{os.getpid()}.tmp{path.suffix}")
    try:
        yield tmp
        check_replaceable(path)
        note_replacing(path, shown=shown)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def write_text(path, text):
    """Writes a whole text file atomically (beside it, then renamed)."""
    with ResultFile(path) as r:
        r.f.write(text)
    return Path(path)


_UNSAFE = re.compile(r"[^A-Za-z0-9._+-]+")


def default_name(name, fallback="system"):
    """A file-name stem from a name that came from a file: letters, digits and . _ + - only, no
    leading dot, at most 80 characters; nothing that could name a folder."""
    stem = _UNSAFE.sub("_", str(name or "")).strip("._-")[:80]
    return stem or fallback


MAX_SIGNAL_TIME = 1e9  # s: a signal time beyond this is no time a run reaches (and overflows a step count)


def csv_lines(path, what, form):
    """[(line number, fields)] of a CSV file, the file's own line numbers, blank lines and lines
    starting with ``#`` skipped, a UTF-8 byte-order mark allowed; ValueError naming the file
    (``what``: "signal file", ...) if it is missing or not text (``form``: what it should be)."""
    import csv

    if not path.is_file():
        raise ValueError(f"{what} not found: {path}")
    try:
        with open(path, newline="", encoding="utf-8-sig") as f:
            return [(n, r) for n, r in enumerate(csv.reader(f), start=1)
                    if r and any(x.strip() for x in r) and not r[0].lstrip().startswith("#")]
    except UnicodeDecodeError:
        raise ValueError(f"{path}: not UTF-8 text ({form})") from None


def read_signal(path):
    """A signal in time from a CSV file: a header ``time,<name>``, then rows of time (s) and
    value, in degrees if the name ends in ``_deg`` (``time,heading_deg``) and in SI units
    otherwise (``time,yaw_setpoint``). Lines starting with ``#`` and blank lines are skipped; a
    UTF-8 byte-order mark is allowed. Returns [(t, value in SI)], checked: at least one row,
    exactly two fields per row (a decimal comma would make three), finite values, times
    increasing and at most MAX_SIGNAL_TIME. Raises ValueError naming the file and its line."""
    import math

    path = Path(path)
    lines = csv_lines(path, "signal file", "a CSV of time and value")
    if not lines or len(lines[0][1]) != 2 or lines[0][1][0].strip() != "time":
        got = ",".join(lines[0][1]) if lines else "nothing"
        raise ValueError(f"{path}: expected a header 'time,<name>' (a name ending in _deg for degrees, any other "
                         f"for SI units), got {got!r}" + (f" on line {lines[0][0]}" if lines else ""))
    scale = math.pi / 180.0 if lines[0][1][1].strip().endswith("_deg") else 1.0
    out = []
    for k, r in lines[1:]:
        if len(r) != 2:
            raise ValueError(f"{path}, line {k}: {','.join(r)!r} has {len(r)} fields, not 2 (time, value; the "
                             f"decimal separator is a point)")
        try:
            t, v = float(r[0]), float(r[1]) * scale
        except ValueError:
            raise ValueError(f"{path}, line {k}: {','.join(r)!r} is not two numbers") from None
        if not (math.isfinite(t) and math.isfinite(v)):
            raise ValueError(f"{path}, line {k}: values must be finite")
        if abs(t) > MAX_SIGNAL_TIME:
            raise ValueError(f"{path}, line {k}: time {t:g} s is beyond {MAX_SIGNAL_TIME:g} s")
        if out and t <= out[-1][0]:
            raise ValueError(f"{path}, line {k}: times must increase ({t} after {out[-1][0]})")
        out.append((t, v))
    if not out:
        raise ValueError(f"{path}: no rows after the header")
    return out


def same_file(a, b):
    """True if the two paths name the same file (or the same path where either does not exist yet)."""
    a, b = Path(a), Path(b)
    try:
        if a.exists() and b.exists():
            return os.path.samefile(a, b)
    except OSError:
        pass
    return a.resolve() == b.resolve()


def check_output(out, inputs, option="--out"):
    """Refuses, before anything runs, an output path that is one of the inputs (a system file,
    an FMU, a signal or schedule CSV read), that is a folder, or whose folder cannot be one (a
    file is in its place). (That it replaces an earlier file is said by announce_replacing.)"""
    out = Path(out)
    for p in inputs:
        if p is not None and same_file(out, p):
            raise FileLimitError(f"{option} {out} is an input of this command; choose another path")
    if out.is_dir() and not out.is_symlink():
        raise FileLimitError(f"{option} {out} is a folder; give a file path, such as {out}/<name>.csv")
    check_replaceable(out, option)
    for parent in out.parents:
        if parent.exists() and not parent.is_dir():
            raise FileLimitError(f"{option} {out}: {parent} is a file, not a folder; choose another path")
