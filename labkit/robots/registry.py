"""The registry of robot models: how each is built, and what the views call to draw it.

:data:`MODELS` is what a robot config's ``[robot] model`` may name; a model names its entry by
``model_key``. An entry's ``views`` are *names* that :mod:`labkit.viz` looks up in its own tables
(``VISUALS``, ``WORKSPACES``, ``URDF``), not viz's callables: ``robots`` may not import ``viz``
(``labkit.IMPORT_RULES``), and as data an entry is complete, and the same on a Pi without the viz
extra, the moment ``labkit.robots`` is imported. A fourth robot is one entry here
(``tests/test_robot_interface.py`` registers a toy arm that way).
"""

from dataclasses import dataclass, field
from typing import Callable, Mapping

from labkit.errors import InputError
from labkit.robots.desktop_arm import desktop_arm
from labkit.robots.panda import panda
from labkit.robots.scara import ParallelScara

__all__ = ["ModelEntry", "MODELS", "CHAIN_VIEWS", "robot_model", "views_of"]


@dataclass(frozen=True)
class ModelEntry:
    """One registered model: its factory and what the views call for it.

    Parameters
    ----------
    make : callable
        Builds the model with the paper's dimensions (no arguments).
    views : mapping of str to object
        ``"visual"`` (``"chain"``, ``"scara"``), ``"workspace"`` (``"five_bar"``, ``"samples"``,
        ``"joints"``) and ``"urdf"``: names in viz's tables; ``"gripper"``: what a chain visual draws at
        the tool; optional ``"demo_loop"``: ``(centre, radius)`` of the demo's task-space loop
        ``p_k = centre_k + radius_k (cos s, sin s, sin 2s)_k``, metres.

    Examples
    --------
    >>> from labkit.robots import MODELS
    >>> MODELS["parallel_scara"].views["visual"], MODELS["panda"].views["workspace"]
    ('scara', 'joints')
    """

    make: Callable[[], object]
    views: Mapping[str, object] = field(default_factory=dict)


#: the models a robot config's ``[robot] model`` may name: how each is built and drawn
MODELS = {
    "desktop_arm": ModelEntry(desktop_arm, {"visual": "chain", "gripper": "claw", "workspace": "samples",
                                            "urdf": "chain", "demo_loop": ((0.30, 0.0, 0.20), (0.04, 0.07, 0.02))}),
    "parallel_scara": ModelEntry(ParallelScara, {"visual": "scara", "workspace": "five_bar", "urdf": "scara",
                                                 "demo_loop": ((0.0, 0.115), (0.035, 0.025))}),
    "panda": ModelEntry(panda, {"visual": "chain", "gripper": "hand", "workspace": "joints", "urdf": "chain"}),
}

#: the views of a serial chain no entry names (a student's own DH chain; its ``model_key`` is None)
CHAIN_VIEWS = {"visual": "chain", "gripper": "sphere", "workspace": "joints", "urdf": "chain"}


def robot_model(name):
    """A new model with the paper's dimensions, by its :data:`MODELS` key (a config's ``[robot] model``).

    Parameters
    ----------
    name : str
        ``"desktop_arm"``, ``"parallel_scara"`` or ``"panda"``.

    Returns
    -------
    RobotModel

    Examples
    --------
    >>> from labkit.robots import robot_model
    >>> robot_model("parallel_scara").n
    2
    >>> robot_model("scara")
    Traceback (most recent call last):
    ...
    labkit.errors.InputError: no robot model 'scara'; allowed: desktop_arm, parallel_scara, panda
    """
    if name not in MODELS:
        raise InputError(f"no robot model {name!r}; allowed: {', '.join(MODELS)}")
    return MODELS[name].make()


def views_of(robot):
    """The views of ``robot``'s :data:`MODELS` entry, by ``model_key``; a DH chain without one: :data:`CHAIN_VIEWS`.

    Parameters
    ----------
    robot : RobotModel or Chain
        The model to draw.

    Returns
    -------
    mapping of str to object
        The views (see :class:`ModelEntry`).

    Examples
    --------
    >>> from labkit.kinematics import Chain, RevoluteDH
    >>> from labkit.robots import robot_model, views_of
    >>> views_of(robot_model("desktop_arm"))["gripper"], views_of(Chain([RevoluteDH(a=0.1)]))["visual"]
    ('claw', 'chain')
    >>> views_of(object())
    Traceback (most recent call last):
    ...
    labkit.errors.InputError: cannot draw <object object at ...>: it has no model_key naming an entry of labkit.robots.MODELS (desktop_arm, parallel_scara, panda) and is no DH chain
    """
    key = getattr(robot, "model_key", None)
    if key is not None:
        if key not in MODELS:
            raise InputError(f"{robot!r} has model_key {key!r}, which labkit.robots.MODELS does not hold; "
                             f"allowed: {', '.join(MODELS)} (register the model there)")
        return MODELS[key].views
    if callable(getattr(robot, "fkine_all", None)) and hasattr(robot, "links"):
        return CHAIN_VIEWS
    raise InputError(f"cannot draw {robot!r}: it has no model_key naming an entry of labkit.robots.MODELS "
                     f"({', '.join(MODELS)}) and is no DH chain")
