"""What the validity check reports: the rules' names and one :class:`Finding` per violation."""

from dataclasses import dataclass
from typing import Optional

#: Rules an expert may downgrade to warnings (the input rules and the final guard cannot be).
RULES = ("profile-self-intersection", "trajectory-self-intersection", "local-overlap", "global-overlap",
         "band-overlap")
INPUT_RULE = "input"


@dataclass
class Finding:
    """One violated rule: where (profile parameter p, trajectory fraction x, arc length s) and why."""

    rule: str
    message: str
    severity: str = "error"
    p: Optional[float] = None
    x: Optional[float] = None
    s: Optional[float] = None

    def __str__(self):
        return "%s%s: %s" % (self.rule, " (warning)" if self.severity == "warning" else "", self.message)

    def as_dict(self):
        return {"rule": self.rule, "severity": self.severity, "message": self.message, "p": self.p, "x": self.x,
                "s": self.s}


def finding(rule, message, p=None, x=None, s=None):
    """An error :class:`Finding` of ``rule`` with its place as floats (the orchestrator turns
    the downgraded rules' findings into warnings)."""
    return Finding(rule, message, "error", None if p is None else float(p), None if x is None else float(x),
                   None if s is None else float(s))


def format_findings(findings):
    """One message for a :class:`ValidityError`: the finding, or "N problems: (1) ...; (2) ..."."""
    if len(findings) == 1:
        return str(findings[0])
    return "%d problems: " % len(findings) + "; ".join("(%d) %s" % (i + 1, f) for i, f in enumerate(findings))
