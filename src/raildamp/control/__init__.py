"""Control laws: how the damper is commanded. One law per module, registered by name.

========== ===================== ==============================================
CLI name   paper label           law
========== ===================== ==============================================
passive    passive               c = cs
sh         SH                    skyhook, Eq. 4
dv         DV                    displacement–velocity, Eq. 5
sh-dv      mixed SH–DV           frequency selector over SH / DV, Eq. 6
new-sh     new SH                skyhook with velocity-region α, Eq. 7–8
new-dv     new DV                DV with velocity-region β, Eq. 9–10
new-sh-dv  new mixed SH–DV       selector over new SH / new DV, Eq. 11
gh         GH                    groundhook
sh-gh      hybrid SH–GH          Goncalves & Ahmadian (2003)
add        ADD                   acceleration-driven damping
sh-add     mixed SH–ADD          Savaresi & Spelta (2007)
========== ===================== ==============================================

and, over every damper at once (a :class:`VectorLaw`, for a model with dampers on two
bogies): ``modal-sh``, skyhook on the carbody's lateral and yaw modes.
"""

from . import (  # noqa: F401  (registration order = law ids)
    passive,
    skyhook,
    displacement_velocity,
    mixed_sh_dv,
    new_skyhook,
    new_displacement_velocity,
    new_mixed_sh_dv,
    groundhook,
    hybrid_sh_gh,
    acceleration_driven,
    mixed_sh_add,
)
from .base import (
    PAPER_LAWS as PAPER_LAWS,
    ControlLaw as ControlLaw,
    Law as Law,
    get_law as get_law,
    list_laws as list_laws,
    list_vector_laws as list_vector_laws,
    pack_parameters as pack_parameters,
)
from .user import UserLaw as UserLaw
from .vector import VectorLaw as VectorLaw
from .modal_skyhook import MODAL_SKYHOOK as MODAL_SKYHOOK, ModalSkyhook as ModalSkyhook
from .base import register_vector_law as _register_vector_law
from ._layout import declared_parameters as declared_parameters, seal as _seal

_register_vector_law(MODAL_SKYHOOK)
_seal()  # every built-in law's parameters are declared: the packed layout is fixed

# the public API (tests/test_docstrings.py: each name documented, each re-export listed)
__all__ = [
    "PAPER_LAWS", "ControlLaw", "Law", "get_law", "list_laws", "list_vector_laws",
    "pack_parameters", "declared_parameters", "UserLaw",
    "VectorLaw", "MODAL_SKYHOOK", "ModalSkyhook"
]
