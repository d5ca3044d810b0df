"""A model that this project did not export: a pythonfmu FMU (FMI 2.0 Co-Simulation; pythonfmu's
own C++ binary runs the Python class below), for the tests of fmu-host on FMUs from elsewhere.
Semi-implicit Euler substeps of an oscillator, with a parameter of every FMI 2.0 type and a log
line per step; a negative stiffness fails the step with an error message."""
from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Boolean, Integer, Real, String
from pythonfmu.enums import Fmi2Status


class Oscillator(Fmi2Slave):
    description = "An oscillator stepped by semi-implicit Euler substeps (pythonfmu)"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.k = 4.0
        self.x = 1.0
        self.v = 0.0
        self.substeps = 10
        self.damped = False
        self.label = "osc"
        self.register_variable(Real("k", causality=Fmi2Causality.parameter, variability=Fmi2Variability.tunable))
        self.register_variable(Integer("substeps", causality=Fmi2Causality.parameter, variability=Fmi2Variability.tunable))
        self.register_variable(Boolean("damped", causality=Fmi2Causality.parameter, variability=Fmi2Variability.tunable))
        self.register_variable(String("label", causality=Fmi2Causality.parameter, variability=Fmi2Variability.tunable))
        self.register_variable(Real("x", causality=Fmi2Causality.output))
        self.register_variable(Real("v", causality=Fmi2Causality.output))

    def do_step(self, current_time, step_size):
        if self.k < 0:
            self.log(f"k = {self.k} is negative: the oscillator would diverge", status=Fmi2Status.error)
            return False
        h = step_size / self.substeps
        for _ in range(self.substeps):
            a = -self.k * self.x - (0.5 * self.v if self.damped else 0.0)
            self.v += h * a
            self.x += h * self.v
        self.log(f"{self.label} stepped to {current_time + step_size:.3f} s", category="logAll")
        return True
