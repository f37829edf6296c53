"""The registry of vehicle models: built-in models register themselves when imported,
:func:`load_model_file` registers the models of a user's Python file (``--model-file``).
"""

from __future__ import annotations

import hashlib
import importlib.util
import sys
from pathlib import Path

from ..errors import ConfigError, did_you_mean
from ..parameters.parts import provide_model_parameters
from .base import VehicleModel

__all__ = ["register_model", "get_model", "list_models", "load_model_file",
           "declared_model_parameters", "DEFAULT_MODEL"]

#: The model every command uses unless told otherwise.
DEFAULT_MODEL = "quarter-lateral"

_MODELS: dict[str, VehicleModel] = {}


def register_model(model: VehicleModel, *, replace: bool = False) -> VehicleModel:
    """Add ``model`` to the registry under its name (validated first).

    Parameters
    ----------
    model : VehicleModel
        The model; :meth:`VehicleModel.validate` runs first.
    replace : bool
        Replace a different model already registered under the same name.

    Returns
    -------
    VehicleModel
        ``model``.

    Raises
    ------
    ConfigError
        An invalid model, its name taken (without ``replace``), or the name of a built-in
        model (never replaced).
    """
    _check_registrable(model, replace=replace)
    _MODELS[model.name] = model
    return model


def _check_registrable(model: VehicleModel, *, replace: bool) -> None:
    model.validate()
    known = _MODELS.get(model.name)
    if known is None or known is model:
        return
    if getattr(known, "builtin", False):
        raise ConfigError(f"a model named {model.name!r} is built in: a new model needs "
                          "another name")
    if not replace:
        raise ConfigError(f"a model named {model.name!r} is already registered")


def get_model(name: str | VehicleModel | None = None) -> VehicleModel:
    """The registered model called ``name`` (default :data:`DEFAULT_MODEL`).

    Parameters
    ----------
    name : str or VehicleModel, optional
        A registered name (``raildamp models``); a model is returned as it is.

    Returns
    -------
    VehicleModel
        The model.

    Raises
    ------
    UnknownNameError
        No model of that name.
    """
    if isinstance(name, VehicleModel):
        return name
    key = DEFAULT_MODEL if name is None else str(name).strip().lower()
    if key not in _MODELS:
        raise did_you_mean(str(name), list(_MODELS), what="model")
    return _MODELS[key]


def list_models() -> list[VehicleModel]:
    """Every registered model (built-in first).

    Returns
    -------
    list of VehicleModel
        The models, in registration order.
    """
    return list(_MODELS.values())


def load_model_file(path) -> list[VehicleModel]:
    """Import a Python file and register every :class:`VehicleModel` instance it defines
    at module level (``MODEL = MyModel()``); returns them.

    Parameters
    ----------
    path : str or path-like
        The Python file.

    Returns
    -------
    list of VehicleModel
        The models it defines, registered.

    Raises
    ------
    ConfigError
        A missing file, one that fails to import, or one without a model.
    """
    path = Path(path)
    if path.is_dir():
        raise ConfigError(f"model file {str(path)!r} is a folder: give the Python file that "
                          "defines the model")
    if not path.is_file():
        raise ConfigError(f"model file {str(path)!r} does not exist")
    # a name fixed by the path: cached kernels that use the file's functions find it again
    digest = hashlib.sha256(str(path.resolve()).encode()).hexdigest()[:16]
    name = f"raildamp_user_model_{digest}"
    if name in sys.modules:  # already imported in this process: the same objects
        found = [v for v in vars(sys.modules[name]).values() if isinstance(v, VehicleModel)]
        if found:  # registered again: another file may have taken a name since
            for model in found:
                register_model(model, replace=True)
            return found
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:
        raise ConfigError(f"cannot import model file {str(path)!r}")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    try:
        spec.loader.exec_module(module)
    except SystemExit as exc:  # the file's own exit must not end the command silently
        del sys.modules[name]
        raise ConfigError(f"model file {str(path)!r} called sys.exit({exc.code!r}) while "
                          "it was imported") from None
    except Exception as exc:  # a user file: any failure becomes one clear line
        del sys.modules[name]
        first = (str(exc).strip().splitlines() or [""])[0]
        raise ConfigError(f"model file {str(path)!r} failed to import: "
                          f"{type(exc).__name__}: {first}") from None
    found = [v for v in vars(module).values() if isinstance(v, VehicleModel)]
    if not found:
        del sys.modules[name]
        raise ConfigError(f"model file {str(path)!r} defines no VehicleModel instance "
                          "(e.g. MODEL = MyModel())")
    try:
        for model in found:  # all of them, before any is registered
            _check_registrable(model, replace=True)
    except ConfigError as exc:
        del sys.modules[name]
        raise ConfigError(f"model file {str(path)!r}: {exc}") from None
    for model in found:
        register_model(model, replace=True)
    return found


def declared_model_parameters() -> dict:
    """Every registered model's own parameter declarations, by name (the first model to
    declare a name gives its declaration): what a TOML file's ``[vehicle]`` may hold
    beyond the quarter's fields.

    Returns
    -------
    dict of str to Parameter
        The declarations.
    """
    out: dict = {}
    for model in _MODELS.values():
        for p in model.parameters:
            out.setdefault(p.name, p)
    return out


provide_model_parameters(declared_model_parameters)
