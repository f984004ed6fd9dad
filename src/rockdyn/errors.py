"""One exception family for everything rockdyn refuses or fails to do."""


class RockdynError(Exception):
    """Base class of every rockdyn error."""


class ConfigError(RockdynError):
    """A case file is malformed: the message names the field and the allowed range."""

    def __init__(self, field: str, message: str):
        self.field = field
        super().__init__(f"{field}: {message}")


class AdequacyError(ConfigError):
    """Particle spacing too coarse for the input's frequency content (paper Eq. 1)."""


class YadeNotFound(RockdynError):
    """The yade binary is not installed or not on PATH."""


class LammpsNotFound(RockdynError):
    """LAMMPS (the lmp program of PyPI's lammps wheel) or, for ranks > 1, mpiexec is not installed."""


class RunFailed(RockdynError):
    """An engine run ended without writing done.json (crash, timeout, blow-up)."""


class Interrupted(RunFailed):
    """rockdyn got SIGTERM, SIGINT or SIGHUP while an engine ran; the engine was stopped."""

    def __init__(self, signum: int):
        import signal

        self.signum = signum
        super().__init__(f"interrupted by {signal.Signals(signum).name}; the run was stopped")
