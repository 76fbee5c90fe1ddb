"""Packages that import a submodule only when one of its names is first used (PEP 562).

``labkit.learn`` (torch stays out until a network is built) and ``labkit.cells`` (the Pi's sorting run
never loads the teaching cell's speech and video stack) export names this way.
"""

import importlib
import sys

__all__ = ["lazy_exports"]


def lazy_exports(package, where):
    """``__all__``, ``__getattr__`` and ``__dir__`` for a package whose names load their submodule on first use.

    Parameters
    ----------
    package : str
        The package's ``__name__``.
    where : dict of str to list of str
        Each submodule's full name and the public names it defines.

    Returns
    -------
    all_names : list of str
        Every public name, for ``__all__``.
    getattr_ : callable
        The package's ``__getattr__``: imports the submodule that defines a name, keeps the value
        in the package (so the next access is a plain lookup) and returns it; a submodule's own
        name imports that submodule.
    dir_ : callable
        The package's ``__dir__``: what is loaded plus every public name.

    Examples
    --------
    >>> from labkit._lazy import lazy_exports
    >>> names, getattr_, dir_ = lazy_exports("labkit.cells", {"labkit.cells.sim_scara": ["SimScara"]})
    >>> names, getattr_("SimScara").__module__
    (['SimScara'], 'labkit.cells.sim_scara')
    """
    module_of = {name: module for module, names in where.items() for name in names}

    def getattr_(name):
        namespace = sys.modules[package].__dict__
        module = module_of.get(name)
        if module is None:
            if name.startswith("__"):
                raise AttributeError(f"module {package!r} has no attribute {name!r}")
            try:                                       # a submodule not imported yet
                return importlib.import_module(f"{package}.{name}")
            except ModuleNotFoundError as exc:
                if exc.name != f"{package}.{name}":
                    raise
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(module), name)
        namespace[name] = value
        return value

    def dir_():
        return sorted(set(sys.modules[package].__dict__) | set(module_of))

    return list(module_of), getattr_, dir_
