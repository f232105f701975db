"""The catalogue of shipped systems and their variants, as data: systems.json beside this module
lists each one (its wiring, the FMU of each instance, its SSP parameter sets applied in order,
its derivations, stop time, metrics, description and sources), and the .ssv files beside it
hold every tuned value with its source. wriggle.systems builds a system from its entry; the
command line, the baseline recorder, the tests and the README's systems table read the list
from here.

A new configuration is one entry in systems.json and, if it sets values of its own, one
parameter set file."""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

from wriggle.errors import WriggleError
from wriggle.orchestrator.errors import alternatives
from wriggle.orchestrator.ssp import parameter_set_entries

HOME = Path(__file__).resolve().parent
FILE = HOME / "systems.json"
FIELDS = {"name", "title", "variant", "wiring", "fmus", "disconnect", "parameters", "calibrated", "derivations", "carries_hover",
          "stop_time", "experiment", "configuration", "aero", "metrics", "description", "sources"}
REQUIRED = {"name", "title", "wiring", "fmus", "parameters", "stop_time", "metrics", "description", "sources"}


@dataclass(frozen=True)
class Entry:
    """One system of the catalogue (the fields of systems.json; SI units)."""
    name: str
    title: str                    # one line, for tables
    wiring: str                   # a builder of wriggle.systems.WIRINGS
    fmus: dict                    # instance -> model identifier of a shipped FMU
    parameters: tuple             # parameter set files beside systems.json, applied in order
    stop_time: float              # s
    metrics: tuple                # the wriggle summary's figures its runs report, and named metrics
                                  # (KIND:INSTANCE.VARIABLE, wriggle.orchestrator.metrics) its System declares
    description: str
    sources: tuple
    variant: bool = False         # a variant of a shipped system, chosen by experiment/configuration/aero
    disconnect: tuple = ()        # outputs "<instance>.<variable>" the wiring connects and this system does not
    calibrated: dict = field(default_factory=dict)  # parameter -> the name of a calibrated constant (wriggle._models)
    derivations: tuple = ()       # rules of wriggle.derivations, added after the parameters
    carries_hover: dict = None    # {"parameters": its trimmed hover's file, "retrim": the command that re-trims}
    experiment: str = None        # "flight" or "heading": what --configuration and --aero choose among
    configuration: str = None
    aero: str = None              # the wing model: stroke-averaged or quasi-steady

    @property
    def shipped(self):
        return not self.variant


def _entry(raw, where, home):
    unknown = set(raw) - FIELDS
    if unknown:
        raise WriggleError(f"{where}: unknown field {sorted(unknown)[0]!r}; {alternatives(sorted(unknown)[0], sorted(FIELDS), 'fields')}")
    missing = REQUIRED - set(raw)
    if missing:
        raise WriggleError(f"{where}: no {sorted(missing)[0]!r}")
    kw = dict(raw)
    for key in ("parameters", "metrics", "sources", "disconnect", "derivations"):
        if key in kw:
            kw[key] = tuple(kw[key])
    kw["stop_time"] = float(kw["stop_time"])
    for f in kw["parameters"] + ((kw["carries_hover"]["parameters"],) if kw.get("carries_hover") else ()):
        if not (home / f).is_file():
            raise WriggleError(f"{where}: parameter set {f} not found beside it")
    return Entry(**kw)


def read(path=FILE):
    """({name: Entry} in the file's order, {preset kind: {preset: [files]}}) of a catalogue file."""
    data = json.loads(Path(path).read_text())
    entries = {}
    for k, raw in enumerate(data["systems"]):
        e = _entry(raw, f"{Path(path).name}: system {raw.get('name', k)!r}", Path(path).resolve().parent)
        if e.name in entries:
            raise WriggleError(f"{Path(path).name}: two systems named {e.name!r}")
        entries[e.name] = e
    return entries, data.get("presets", {})


def load(path=FILE):
    """Makes the catalogue file ``path`` (its parameter sets beside it) this process's catalogue:
    ENTRIES, PRESETS, SHIPPED, NAMES and every lookup below read it. Returns ENTRIES."""
    global HOME, ENTRIES, PRESETS, SHIPPED, NAMES
    ENTRIES, PRESETS = read(path)
    HOME = Path(path).resolve().parent
    SHIPPED = tuple(name for name, e in ENTRIES.items() if e.shipped)   # the shipped systems, in the file's order
    NAMES = tuple(ENTRIES)                                              # every system, variants too
    return ENTRIES


load()


def entry(name):
    """The catalogue's entry of a system by name; WriggleError naming the nearest ones."""
    e = ENTRIES.get(name)
    if e is None:
        raise WriggleError(f"no shipped system {name!r}; {alternatives(name, NAMES)}; shipped: {', '.join(SHIPPED)}")
    return e


def path(file):
    """The path of one of the catalogue's parameter set files."""
    return HOME / file


def choices(experiment, key, **given):
    """The values of ``key`` (configuration or aero) among the entries of an experiment that
    match ``given``, in the catalogue's order."""
    out = []
    for e in ENTRIES.values():
        if e.experiment == experiment and all(getattr(e, k) == v for k, v in given.items() if v is not None):
            if getattr(e, key) not in out:
                out.append(getattr(e, key))
    return out


def select(experiment, configuration, aero=None):
    """The entry of an experiment ("flight" or "heading") for a configuration and a wing model
    (None: the configuration's shipped system); ValueError naming what there is."""
    confs = choices(experiment, "configuration")
    if configuration not in confs:
        raise ValueError(f"unknown configuration {configuration!r}; choose {', '.join(confs)}")
    found = [e for e in ENTRIES.values() if e.experiment == experiment and e.configuration == configuration
             and (e.aero == aero if aero is not None else e.shipped)]
    if not found:
        have = choices(experiment, "aero", configuration=configuration)
        raise ValueError(f"the {configuration} configuration's {experiment} has no {aero} wings; "
                         f"choose {' or '.join(have)} (or leave the wing model out)")
    return found[0]


def settings(*files):
    """The values of parameter set files as [(key, text)] for System.set, in order: a value with
    a unit as "<number><unit>" (the unit as the command line writes it), an enumeration by its
    name."""
    out = []
    for f in files:
        for key, text, unit, _ in parameter_set_entries(path(f)):
            out.append((key, f"{text}{unit}" if unit else text))
    return out


def preset(kind, name):
    """A preset's settings ([(key, text)]): kind "sensing", name ideal, realistic or
    motion-capture (PRESETS lists them)."""
    group = PRESETS.get(kind)
    if group is None:
        raise WriggleError(f"no preset kind {kind!r}; the catalogue has {', '.join(PRESETS)}")
    if name not in group:
        raise WriggleError(f"no {kind} preset {name!r}; choose {', '.join(group)}")
    return settings(*group[name])


def sources(file):
    """{key: the source the parameter set file gives for it}."""
    return {key: about for key, _, _, about in parameter_set_entries(path(file))}


TABLE_BEGIN = "<!-- BEGIN systems: generated from the catalogue by make docs -->"
TABLE_END = "<!-- END systems -->"


def table():
    """The README's systems table, generated: one row per shipped system and variant."""
    rows = ["| system | wings | what it is | run | parameter sets |", "|---|---|---|---|---|"]
    for e in ENTRIES.values():
        wings = e.fmus.get("wing_aero")
        wings = {"WingAeroStrokeAveraged": "stroke-averaged", "WingAeroQuasiSteady": "quasi-steady"}.get(wings, wings)
        name = f"`{e.name}`" + (" (variant)" if e.variant else "")
        rows.append(f"| {name} | {wings or 'none'} | {e.title} | {e.stop_time:g} s | {', '.join(e.parameters)} |")
    return "\n".join(rows) + "\n"


def with_table(text):
    """``text`` (a README) with its systems table, between TABLE_BEGIN and TABLE_END, made anew."""
    head, sep, rest = text.partition(TABLE_BEGIN)
    if not sep or TABLE_END not in rest:
        raise WriggleError(f"no systems table ({TABLE_BEGIN} ... {TABLE_END}) in the text")
    return head + TABLE_BEGIN + "\n" + table() + TABLE_END + rest.partition(TABLE_END)[2]
