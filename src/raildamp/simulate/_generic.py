"""The generic batched RK4 kernel: any model, damper model, sensor chain and law.

One kernel is compiled per structure (model, damper model, sensor layout; every built-in
law in it, chosen by the id in its row, or one user law) from the templates below with
their globals rebound (:func:`raildamp._jit.rebind`), and cached on disk. Plain arrays and
scalars only; no exceptions; the status of each scenario is written to its ``OUT_STATUS``
column.

The RK4 state of a scenario is ``x = (q, q̇, z)`` with ``z = (z_damper, z_sensor, E)``:
the model's coordinates and rates, each damper's own states, the sensor chain's
continuous states and the energy each damper dissipated (``Ė_j = F_j·vr_j``); a damper
or sensor chain addresses its states in ``z`` by offset. Outside the integrator the kernel
keeps only a sampled controller's memory: the accelerations ``q̈`` held from the end of the
previous step (what ``a_body`` is, as in the paper's reading of the selector), the
coefficients held by ``sampled`` evaluation, and the sensor chain's sampled memory.

Scenarios run in blocks of ``LANES`` in lock-step (the lanes): every vector is a row of
one block buffer, row ``r`` of lane ``l`` at ``w[r·LANES + l]`` (:func:`buffer_rows`), and
each piece of a step is a loop over the lanes, so that the pieces written as straight-line
code (a model's lane forms, a block's one built-in law, a stateless damper, the RK4
updates) vectorise across the scenarios, while the others run lane by lane on views of
the lane (docs/architecture.md). A step, as the hand-scheduled quarter-vehicle kernel
(``_kernel``) does it:

1. at a controller sample (every step under ``stage`` evaluation, every controller
   period under ``sampled``): the sensor chain's ``sample``; under ``sampled`` the laws'
   coefficients from the state at the step's start are held;
2. four RK4 stages; at each, the inputs (each delayed by its ``τ_i``), the true
   measurements, what the sensors make of them, the laws (``stage``) or the held
   coefficients (``sampled``), the damper forces, the model's accelerations;
3. at the end: the laws at the new state (with the held acceleration of the step's start),
   the coefficient applied there (the law's, or the held one), the damper forces and the
   accelerations, which become the held ``q̈``; the outputs, the metric sums, the
   divergence check and the history row.

Output columns: the layout of :mod:`raildamp.simulate.columns` (the base columns, then a
sum of squares and a peak per model output, then per damper its energy, ``Σd²``,
``max|d|``, ``ΣF²`` and its counts at ``cmin`` and ``cmax``), as every kernel writes it.

Where the code is
-----------------
This module names the engine's entry points where the engine and the tests reach them;
each piece lives in the module of its job:

- :mod:`~raildamp.simulate._generic_slots`: the globals the templates read (sizes, pieces,
  rows), the block buffer's rows and the sizes of a structure (``layout``,
  ``buffer_size``);
- :mod:`~raildamp.simulate._generic_inputs`: the track inputs (``excite``, the sine by
  rotations);
- :mod:`~raildamp.simulate._generic_model`: the model on a lane, the true measurements;
- :mod:`~raildamp.simulate._generic_stage`: the laws, damper forces and derivatives of an
  RK4 stage;
- :mod:`~raildamp.simulate._generic_outputs`: the metric sums and a lane's results;
- :mod:`~raildamp.simulate._generic_batch`: the batch loop;
- :mod:`~raildamp.simulate._generic_build`: a structure's kernel, built and cached
  (``build``).
"""

from __future__ import annotations

from ._generic_build import _KERNELS, build, source_key
from ._generic_inputs import _sine_inputs_template, _sine_sync, excite
from ._generic_slots import LANES, ROW_NAMES, buffer_rows, buffer_size, layout

__all__ = ["LANES", "ROW_NAMES", "_KERNELS", "_sine_inputs_template", "_sine_sync",
           "buffer_rows", "buffer_size", "build", "excite", "layout", "source_key"]
