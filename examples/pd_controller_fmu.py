"""examples/pd_controller.py's PDController as an FMU, for any FMI tool (pythonfmu, a PyPI
package; the FMU runs where pythonfmu's Python is installed):

    pip install pythonfmu
    pythonfmu build -f examples/pd_controller_fmu.py examples/pd_controller.py -d results/fmus
    wriggle run flight-commands --swap controller=results/fmus/PDControllerFMU.fmu \\
        --set rigid_body.roll0=10deg --stop-time 2

The same variables, units and step as the Python component; the master gives both the same
results, bit for bit."""
from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real

from pd_controller import PDController


class PDControllerFMU(Fmi2Slave):
    author = "wriggle examples"
    description = PDController.__doc__

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.model = PDController()
        for group, causality in (("inputs", Fmi2Causality.input), ("outputs", Fmi2Causality.output),
                                 ("parameters", Fmi2Causality.parameter)):
            for name, start in getattr(PDController, group).items():
                setattr(self.model, name, float(start))
                self.register_variable(self._variable(name, causality), nested=False)

    def _variable(self, name, causality):
        tunable = Fmi2Variability.tunable if causality == Fmi2Causality.parameter else Fmi2Variability.continuous
        return Real(name, causality=causality, variability=tunable,
                    getter=lambda: getattr(self.model, name), setter=lambda v: setattr(self.model, name, v))

    def do_step(self, current_time, step_size):
        self.model.step(current_time, step_size)
        return True
