"""What every compiled form of a parameterisation shares: the joint-space error on its arm.

A form (see :mod:`pinadapt.control.compiled`) holds ``self.arm``, the
:class:`~pinadapt.model.symbolic.SymbolicArm` of its robot.
"""

from __future__ import annotations

from typing import Any

__all__ = ["JointSpaceForm"]


class JointSpaceForm:
    """:meth:`error` and :meth:`difference` of a compiled form, on its ``arm``."""

    arm: Any

    def error(self, q: Any, q_d: Any) -> Any:
        """:math:`q \\ominus q_d` (as the controller: ``pin.difference`` for continuous joints)."""
        if not self.arm.continuous:
            return q - q_d
        return self.arm.difference(self.arm.configuration(q_d), q)

    def difference(self, q0: Any, q1: Any) -> Any:
        """``pin.difference(q0, q1)`` (the velocity filter's displacement)."""
        return self.arm.difference(q0, q1)
