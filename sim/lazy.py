"""Engines that load when a model first runs, not when its module is imported (issue 30: a
light registry): listing models, presets and parameters imports neither numba nor MuJoCo.

* :func:`njit` is numba's decorator, deferred: before numba is loaded it returns a
  :class:`LazyJit` holding the Python function; the first call of any of them (or
  :func:`materialize`, which the engine modules call when they are imported) imports numba,
  compiles every deferred function with its own options, and puts each dispatcher in place of
  its placeholder in every loaded ``sim`` module, so that numba, compiling a caller, finds
  dispatchers (and :data:`prange` as numba's own) among its globals. Once numba is loaded,
  :func:`njit` is numba's.
* :func:`module` is a module imported on its first attribute read (``mujoco`` in the body
  modules): ``mujoco.MjSpec()`` inside a function loads MuJoCo the first time it runs.

This module is level 0: it imports nothing of ``sim``.
"""

from __future__ import annotations

import importlib
import sys
import threading
from typing import Any, Callable

_LOCK = threading.RLock()
_PENDING: list["LazyJit"] = []
_LOADED = False


class LazyJit:
    """A function that numba compiles once numba is loaded (:func:`materialize`)."""

    def __init__(self, fn: Callable, options: dict):
        self.py_func = fn
        self.options = options
        self.dispatcher = None
        self.__name__ = fn.__name__
        self.__qualname__ = fn.__qualname__
        self.__module__ = fn.__module__
        self.__doc__ = fn.__doc__

    def __call__(self, *args, **kwargs):
        if self.dispatcher is None:
            materialize()
        return self.dispatcher(*args, **kwargs)

    def __getattr__(self, name: str) -> Any:  # the dispatcher's own (signatures, py_func, ...)
        if name in ("dispatcher", "py_func", "options"):
            raise AttributeError(name)
        if self.dispatcher is None:
            materialize()
        return getattr(self.dispatcher, name)

    def __repr__(self) -> str:
        return f"<deferred njit {self.__module__}.{self.__qualname__}>"


class _PRange:
    """numba's ``prange`` before numba is loaded: ``range`` in Python, replaced by numba's own in
    every loaded ``sim`` module by :func:`materialize` (numba parallelises only its own)."""

    def __call__(self, *args):
        return range(*args)


_PRANGE = _PRange()
prange: Any = _PRANGE  # numba's own once numba is loaded (materialize sets it here too)


def njit(*args, **options):
    """``numba.njit``, deferred until numba is loaded (see the module docstring). Used as
    ``@njit`` or ``@njit(cache=True, ...)``."""
    if args and callable(args[0]) and not options:
        return njit()(args[0])

    def wrap(fn: Callable):
        with _LOCK:
            if _LOADED:
                import numba
                return numba.njit(**options)(fn)
            lazy = LazyJit(fn, options)
            _PENDING.append(lazy)
            return lazy
    return wrap


def materialize() -> None:
    """Import numba, compile-wrap every deferred function (numba still compiles each on its
    first call, from its cache when it has one) and replace the placeholders, and ``prange``, in
    every loaded ``sim`` module (and the modules that imported them by name)."""
    global _LOADED
    with _LOCK:
        if _LOADED and not _PENDING:
            return
        import numba
        for lazy in _PENDING:
            lazy.dispatcher = numba.njit(**lazy.options)(lazy.py_func)
        _PENDING.clear()
        _LOADED = True
        globals()["prange"] = numba.prange  # for modules imported from now on
        for name, mod in list(sys.modules.items()):
            if mod is None or name == __name__ or not (name == "sim" or name.startswith(("sim.", "tests."))):
                continue
            d = getattr(mod, "__dict__", None)
            if not d:
                continue
            for k, v in list(d.items()):
                if isinstance(v, LazyJit) and v.dispatcher is not None:
                    d[k] = v.dispatcher
                elif v is _PRANGE:
                    d[k] = numba.prange


class _LazyModule:
    """A module imported on its first attribute read."""

    def __init__(self, name: str):
        self.__dict__["_name"] = name
        self.__dict__["_module"] = None

    def _load(self):
        m = self.__dict__["_module"]
        if m is None:
            m = self.__dict__["_module"] = importlib.import_module(self.__dict__["_name"])
        return m

    def __getattr__(self, attr: str) -> Any:
        value = getattr(self._load(), attr)
        self.__dict__[attr] = value  # read once: later reads (a step loop's mj_step) are plain lookups
        return value

    def __repr__(self) -> str:
        state = "loaded" if self.__dict__["_module"] is not None else "not loaded yet"
        return f"<module {self.__dict__['_name']!r} ({state}, sim.lazy)>"


def module(name: str) -> Any:
    """``name`` imported on first use (already imported: the module itself)."""
    return sys.modules.get(name) or _LazyModule(name)


def loaded(name: str) -> bool:
    """Whether module ``name`` is imported (for tests and the benchmark)."""
    return name in sys.modules


#: MuJoCo and its batch module, loaded when a body first builds or steps a model.
mujoco: Any = module("mujoco")
mujoco_batch: Any = module("mujoco.batch")
