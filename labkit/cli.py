"""The ``labkit`` command.

Each subcommand lives with the package it belongs to and registers itself
here through a small ``add_parser(subparsers)`` function, imported lazily so
``labkit --help`` stays fast and light.
"""

import argparse
import importlib
import sys

import labkit

# (module, function) pairs; each function receives argparse's subparsers object
_SUBCOMMANDS = [
    ("labkit.demo", "add_parser"),
    ("labkit.grading.cli", "add_parser"),
    ("labkit.hardware.cli", "add_parser"),
    ("labkit.maker.doctor", "add_parser"),
    ("labkit.maker.cad_cli", "add_parser"),
    ("labkit.viz.cli", "add_parser"),
]


def build_parser():
    """The ``labkit`` argument parser, with every subcommand each module adds through ``add_parser``."""
    parser = argparse.ArgumentParser(
        prog="labkit",
        description="labkit: Jupyter-first robotics courseware (kinematics, vision, learning, "
                    "motion, GPIO) with graded labs and an autograder.",
    )
    parser.add_argument("--version", action="version", version=f"labkit {labkit.__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for module, func in _SUBCOMMANDS:
        try:
            mod = importlib.import_module(module)
        except ImportError:  # a subpackage not yet present in this build
            continue
        getattr(mod, func)(sub)
    return parser


def main(argv=None):
    """Run the ``labkit`` command line with ``argv`` (default ``sys.argv[1:]``); returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 0
    try:
        rc = args.func(args)
    except labkit.errors.LabkitError as exc:
        print(f"labkit {args.command}: error: {exc}", file=sys.stderr)
        return 2
    return 0 if rc is None else int(rc)


if __name__ == "__main__":
    sys.exit(main())
