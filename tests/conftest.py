"""Suite-wide settings.

``LABKIT_FAST=1`` shortens training inside the learning notebooks (fewer parts and
epochs), never their checks; kernels started by the notebook and grading tests
inherit it.
"""

import os

os.environ.setdefault("LABKIT_FAST", "1")
