"""An FMU2Slave instance with a logger that keeps every message, for the tests that read the log."""
import ctypes

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, fmi2CallbackAllocateMemoryTYPE, \
    fmi2CallbackFreeMemoryTYPE, fmi2CoSimulation, fmi2False


class LoggingHost:
    """One FMU2Slave instance with a logger that keeps every message."""

    def __init__(self, fmu, name="damper", start=None, resource_uri=None):
        self.md = read_model_description(fmu)
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.messages = []
        self.slave = FMU2Slave(guid=self.md.guid, unzipDirectory=extract(fmu),
                               modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
        self._callbacks = self._make_callbacks()
        if resource_uri is None:
            self.slave.instantiate(callbacks=self._callbacks)
        else:
            self.slave.component = self.slave.fmi2Instantiate(
                name.encode(), fmi2CoSimulation, self.md.guid.encode(), resource_uri.encode(),
                ctypes.byref(self._callbacks), fmi2False, fmi2False)
        self.start = start or {}

    def _make_callbacks(self):
        def log(env, instance, status, category, message):
            self.messages.append(message.decode())
        self._logger = fmi2CallbackLoggerTYPE(log)
        cb = fmi2CallbackFunctions()
        cb.logger = self._logger
        libc = ctypes.CDLL(None)
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(("calloc", libc))
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(("free", libc))
        from fmpy.logging import addLoggerProxy
        addLoggerProxy(ctypes.byref(cb))
        return cb
