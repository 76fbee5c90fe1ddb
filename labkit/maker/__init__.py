"""The maker's tools: printable parts (OpenSCAD), wiring drawings, ``labkit doctor``.

They sit above the robot runtime (:mod:`labkit.hardware`) and read it, its
configs and the camera model (:mod:`labkit.vision`); the runtime, which
must fit a Pi Zero 2W, never imports them.
"""
