"""``labkit view ROBOT --html out.html``: write a robot's 3-D view (or an animation) as offline HTML."""

import numpy as np

from labkit.errors import InputError
from labkit.robots import MODELS, robot_model
from labkit.viz.demo import demo_html, demo_trajectory
from labkit.viz.viewer import Viewer

#: short names the command also takes for a labkit.robots.MODELS key
SHORT = {"scara": "parallel_scara"}
ROBOTS = tuple(k.replace("_", "-") for k in MODELS) + tuple(SHORT) + ("all",)


def add_parser(sub):
    """Add the ``view`` subcommand (a robot's 3-D view as one offline HTML page) to ``sub``."""
    p = sub.add_parser("view", help="write a 3-D view of a course robot as one offline HTML file")
    p.add_argument("robot", choices=ROBOTS, help="which robot, a labkit.robots.MODELS key with hyphens "
                   "('all': the three-robot animation)")
    p.add_argument("--html", required=True, metavar="PATH", help="where to write the page")
    p.add_argument("--q", type=float, nargs="+", metavar="DEG",
                   help="joint angles in degrees (default: the robot's ready pose)")
    p.add_argument("--animate", action="store_true", help="animate a demo trajectory instead of a still pose")
    p.add_argument("--frames", action="store_true", help="draw every link frame")
    p.set_defaults(func=run)


def _robot(name):
    return robot_model(SHORT.get(name, name.replace("-", "_")))


def run(args):

    """The ``labkit view`` subcommand: write the page(s); returns the exit status."""
    if args.robot == "all":
        demo_html(args.html)
        print(f"wrote {args.html} (desktop arm, Panda and SCARA animation; opens offline)")
        return 0
    robot = _robot(args.robot)
    v = Viewer(live=False, title=f"labkit: {robot.name}")
    if args.animate:
        v.animate(robot, demo_trajectory(robot), dt=0.05, loop=True, trace=True)
    else:
        q = None
        if args.q is not None:
            q = np.radians(args.q)
            if len(q) != robot.n:
                raise InputError(f"{robot.name} has {robot.n} joints; --q got {len(q)} values")
        v.show(robot, q, frames=args.frames)
    v.save_html(args.html)
    print(f"wrote {args.html} ({robot.name}; opens offline in a browser)")
    return 0
