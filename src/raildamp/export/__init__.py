"""From study to controller: the laws as the C99 library in ``c/``, loaded through ctypes,
and exported as FMI 2.0 co-simulation FMUs.

* :func:`c_library_law` -- the law, if the C library has it;
* :func:`controller_vector` -- a law's parameters as the flat vector the C library reads;
* :func:`build_library` / :class:`CController` -- compile ``c/`` with the machine's C
  compiler and run a law from Python (the closed-loop tests put it in the plant's loop);
* :func:`export_fmu` -- the FMU that ``raildamp export-fmu`` writes.
"""

from .binding import CController, build_library
from .fmu import export_fmu
from .sources import CompilerNotFoundError, c_source_dir, find_compiler
from .vector import c_library_law, controller_vector, fmu_parameters

__all__ = ["CController", "build_library", "export_fmu", "CompilerNotFoundError", "c_source_dir",
           "find_compiler", "controller_vector", "fmu_parameters", "c_library_law"]
