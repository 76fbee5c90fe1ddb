"""The registry of robot models: how each is built, and what the views call to draw it.

:data:`MODELS` is what a robot config's ``[robot] model`` may name. Each entry also carries the model's
``views``: the *names* of the 3-D visual, the workspace plot and the URDF writer that :mod:`labkit.viz`
looks up in its own tables (``labkit.viz.visuals.VISUALS``, ``labkit.viz.plots.WORKSPACES``,
``labkit.viz.urdf.URDF``), and the loop the demo animates. A model names its entry by ``model_key``.

The registry holds names, not viz's callables: ``robots`` sits on the model floor and may not import
``viz`` (``labkit.IMPORT_RULES``), and a registry that viz filled in when it was imported would say
different things on a Pi without the viz extra and on a laptop, and in a process before and after
``import labkit.viz``. As data, an entry is complete the moment ``labkit.robots`` is imported, and a
fourth robot is one entry here (``tests/test_robot_interface.py`` registers a toy arm that way).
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
        ``"visual"``: a name in ``labkit.viz.visuals.VISUALS`` (``"chain"``, ``"scara"``); ``"gripper"``:
        what a chain visual draws at the tool; ``"workspace"``: a name in ``labkit.viz.plots.WORKSPACES``
        (``"five_bar"``, ``"samples"``, ``"joints"``); ``"urdf"``: a name in ``labkit.viz.urdf.URDF``
        (``"chain"``, ``"scara"``); ``"demo_loop"``, optional: ``(centre, radius)`` of the task-space loop
        the demo draws, ``p_k = centre_k + radius_k (cos s, sin s, sin 2s)_k`` in metres.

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
    """The kinematic model called ``name`` in :data:`MODELS` (a robot config's ``[robot] model``).

    Parameters
    ----------
    name : str
        A key of :data:`MODELS`: ``"desktop_arm"``, ``"parallel_scara"`` or ``"panda"``.

    Returns
    -------
    RobotModel
        A new model with the paper's dimensions.

    Raises
    ------
    InputError
        If ``name`` is not a key of :data:`MODELS`.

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
    """What the views call for ``robot``: its :data:`MODELS` entry's views, found by its ``model_key``.

    A serial chain that no entry names (``model_key`` None, e.g. a student's ``Chain``) gets
    :data:`CHAIN_VIEWS`.

    Parameters
    ----------
    robot : RobotModel or Chain
        The model to draw.

    Returns
    -------
    mapping of str to object
        The views (see :class:`ModelEntry`).

    Raises
    ------
    InputError
        If ``robot`` names a key :data:`MODELS` does not hold, or has no key and is no DH chain.

    Examples
    --------
    >>> from labkit.kinematics import Chain, RevoluteDH
    >>> from labkit.robots import robot_model, views_of
    >>> views_of(robot_model("desktop_arm"))["gripper"]
    'claw'
    >>> views_of(Chain([RevoluteDH(a=0.1)]))["visual"]
    'chain'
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
