r"""The controller as C: its parts' generated functions and the hand-written engine.

The controller (:class:`~pinadapt.SlotineLi`), its adaptation law, its parameterisation, the
trajectory and, for the deployable controller, its sampling become

- **generated functions** (CasADi, :mod:`pinadapt.codegen.functions`), one library per
  structure: the desired point, the regressor products :math:`Y\hat\theta`, :math:`b` (an
  affine parameterisation's known torque) and :math:`Y^T g`, the momentum form's regressors
  for the composite law, the manifold error of continuous joints;
- **the engine** (``c/*.c`` in this package, with :mod:`pinadapt.codegen`'s
  ``linalg.c``): the controller's equations, the laws and their modifications, the box's
  projection, the velocity filter and the deployable controller's step, all switched at run
  time by integers (:data:`INTS`) and fed the values ``P`` — so gains, bounds, limits, the
  law and its options change without compiling anything.

**The protocol.** A component is compiled when its class defines ``symbolic()``:

- trajectory, parameterisation and plant: ``symbolic() -> (key, values, build)`` with
  ``key`` a ``repr``-stable description of the code's structure, ``values`` its runtime
  numbers and ``build(P)`` the CasADi form of the component from the symbols of its values
  (see :func:`parameterization_functions` and :mod:`pinadapt.simulation.compiled`);
- a law: ``symbolic() -> LawForm``, which engine law it is and its values;
- the controller: ``symbolic() -> ControllerForm``, its switches and values.

``symbolic()`` raises ``NotImplementedError(reason)`` for a configuration it cannot express,
and a component whose numeric methods are overridden below the class that defines
``symbolic`` is not compiled (:func:`not_compiled`): its numbers could differ.

The package: :mod:`~pinadapt.control.compiled.forms` (the engine's integers, the laws' and the
controller's forms, the controller's parts), :mod:`~pinadapt.control.compiled.functions` (the
generated functions), :mod:`~pinadapt.control.compiled.engine` (the engine's source and
library), :mod:`~pinadapt.control.compiled.digital` (the deployable step).
"""

from __future__ import annotations

from .digital import CompiledDigital
from .engine import (
    ENGINE_FILES,
    ENGINE_FLAGS,
    Engine,
    engine_request,
    engine_source,
    load_engine,
    load_parts,
    work_size,
)
from .forms import (
    DIGITAL_PARTS,
    FUNCTIONS,
    INTS,
    LAWS,
    MODIFICATIONS,
    NUMERIC,
    ControllerForm,
    ControllerParts,
    LawForm,
    Values,
    controller_parts,
    law_form,
    not_compiled,
)
from .functions import (
    form_products,
    momentum_functions,
    parameterization_functions,
    regressor_products,
    trajectory_functions,
)

__all__ = [
    "DIGITAL_PARTS",
    "ENGINE_FILES",
    "ENGINE_FLAGS",
    "FUNCTIONS",
    "INTS",
    "LAWS",
    "MODIFICATIONS",
    "NUMERIC",
    "CompiledDigital",
    "ControllerForm",
    "ControllerParts",
    "Engine",
    "LawForm",
    "Values",
    "controller_parts",
    "engine_request",
    "engine_source",
    "form_products",
    "law_form",
    "load_engine",
    "load_parts",
    "momentum_functions",
    "not_compiled",
    "parameterization_functions",
    "regressor_products",
    "trajectory_functions",
    "work_size",
]
