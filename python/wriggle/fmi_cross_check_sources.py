"""The shipped FMUs in the FMI Cross-Check's form (``wriggle crosscheck --fmi-cross-check DIR``):
each FMU, FMI 2.0 and 3.0, with the inputs a shipped closed loop feeds it and its reference
(wriggle.orchestrator.fmi_cross_check), and the results of the importers tested against."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from wriggle.orchestrator import fmi_cross_check as form
from wriggle.orchestrator import run

from . import __version__
from . import catalogue
from .systems import shipped, use_fmi_version

TOOL = "wriggle"
WINDOW = 0.1  # s of each closed loop recorded: 1000 steps of 0.1 ms, a dozen wingbeats


def sources():
    """{model identifier: (shipped system, instance)}: for each FMU, the shipped system in whose
    closed loop most of its inputs move over the first WINDOW (the first such in the catalogue's
    order), so that its check exercises it."""
    best = {}
    for name in catalogue.SHIPPED:
        s = shipped(name)
        keys = [f"{inst}.{v.name}" for inst, comp in s.components.items() for v in comp.md.modelVariables
                if v.causality == "input" and v.type == "Real"]
        r = run(s, stop_time=s.start_time + WINDOW, variables=keys, progress=False)
        moving = dict.fromkeys(s.components, 0)
        for j, key in enumerate(keys):
            moving[key.partition(".")[0]] += int(np.ptp(r.data[:, j]) > 0)
        for inst, comp in s.components.items():
            model = comp.md.coSimulation.modelIdentifier
            if model not in best or moving[inst] > best[model][0]:
                best[model] = (moving[inst], name, inst)
    return {model: (name, inst) for model, (_, name, inst) in best.items()}


def write(root, fmusim=None, progress=print):
    """Writes every shipped FMU of both FMI versions in the layout under ``root`` and runs the
    importers; returns [Model] (their results filled) and FMPy's validation (FMUs, results,
    problems)."""
    root = Path(root)
    models = []
    for model, (system_name, inst) in sources().items():
        for version in (2, 3):
            s = shipped(system_name)
            if version == 3:
                use_fmi_version(s, 3)
            m = form.write_model(root, s, inst, TOOL, __version__, s.start_time + WINDOW,
                                 why=f" (the component {inst})")
            form.run_importers(root, m, TOOL, __version__, fmusim=fmusim)
            progress(f"{m.fmi_version} {m.name}: " + ", ".join(f"{k} {v}" for k, v in m.results.items()))
            models.append(m)
    return models, form.validate_layout(root)
