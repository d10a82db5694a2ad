"""Exceptions with one-line messages that the command line prints as ``error: ...``."""


class GransegError(Exception):
    """Base class: a problem the user can act on; the message is one line naming the bad value."""


class ContractError(GransegError):
    """An input file does not follow the flow-field / concentration file contract."""


class ParameterError(GransegError, ValueError):
    """A run parameter is out of its admissible range."""


class StabilityError(GransegError):
    """A time step or a run left the stability region (non-finite or out-of-bounds values)."""


class ConvergenceError(GransegError):
    """A nonlinear or linear solve did not converge; the message carries the residual history."""
