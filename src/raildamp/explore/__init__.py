"""``raildamp explore``: tune a law by hand in the browser (the ``explore`` extra: Dash).

One concept per module: :mod:`.state` (what the page shows and its URL form),
:mod:`.sliders` (the sliders' ranges), :mod:`.engine` (the engine calls, one at a time,
superseded ones dropped) over :mod:`.answer` (the sweep and histories of a state),
:mod:`.table` (the figures per law), :mod:`.modes` (the linear views) and :mod:`.ride` (the
ride comfort), :mod:`.figures` (Plotly figures), :mod:`.export` (the TOML file and the
``raildamp sweep`` command), :mod:`.tune` (the "tune from here" run), :mod:`.controls` (the
controls' values to and from the state), :mod:`.layout` (the page's components),
:mod:`.app` (the Dash page's callbacks) and :mod:`.server` (127.0.0.1 only). Only
:mod:`.app`, :mod:`.layout` and :mod:`.server` need the extra; the others run on the base
install.
"""

from .state import ExploreState, parameter_controls, state_from_query

__all__ = ["ExploreState", "parameter_controls", "state_from_query", "EXTRA_HINT",
           "missing_extra"]

#: The one line a base install prints for ``raildamp explore``.
EXTRA_HINT = "raildamp explore needs the explore extra: pip install 'raildamp[explore]'"


def missing_extra() -> str | None:
    """The name of the first package of the ``explore`` extra that is not installed.

    Returns
    -------
    str or None
        ``"dash"`` or ``"plotly"``, or None when the extra is installed.
    """
    import importlib.util

    for name in ("dash", "plotly", "werkzeug"):
        if importlib.util.find_spec(name) is None:
            return name
    return None
