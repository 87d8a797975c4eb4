"""Exceptions raised by GenCone.

Every message says what is wrong, where (the input's name, the parameter p or t) and what
to do, in words a CAD user understands. The document object shows the message in the
report view and keeps its last good shape.
"""


class GenConeError(Exception):
    """Base class of every error GenCone raises on purpose."""


class InputError(GenConeError, ValueError):
    """An input cannot be used as given (wrong type, out of range, missing)."""


class ValidityError(GenConeError):
    """The inputs are well formed but the cone they describe is not a valid solid.

    ``findings`` lists what the validity check found (:class:`GenCone.core.validity.Finding`),
    empty when the error comes from elsewhere."""

    def __init__(self, message, findings=None):
        super().__init__(message)
        self.findings = list(findings or [])


class OpenSectionError(InputError):
    """A solid was asked for with a section that is not closed."""


class NonPlanarSectionError(InputError):
    """The section does not lie in a plane."""


class ZeroLengthError(InputError):
    """The trajectory has no length."""


class ProfileError(InputError):
    """The profile (or twist) law breaks one of its rules (thesis III.1.2.1)."""


class TrajectoryError(InputError):
    """The trajectory cannot carry a cone (disconnected, branched, degenerate)."""


class _Titled(type):
    """FreeCAD reports a failed recompute as "<str of the exception's class>: message"."""

    def __str__(cls):
        return cls.title


class FeatureError(GenConeError, metaclass=_Titled):
    """What a document object's recompute raises to FreeCAD when GenCone refuses its inputs:
    the report view reads "GenCone error: <label>: <message>"."""

    title = "GenCone error"
