"""The wheel carries the kernels compiled ahead of time (``pads_models/_kernels*.so``, which
``python -m pads_models.jit_compile`` builds; scripts/dev.py runs it) when the checkout has
them, and is then a wheel of this platform and Python; without them it is a pure wheel whose
kernels compile on first use (pads_models/jit.py)."""

from pathlib import Path

from setuptools import setup
from setuptools.dist import Distribution


class _Distribution(Distribution):
    def has_ext_modules(self):
        return any(Path(__file__).with_name("pads_models").glob("_kernels.*"))


setup(distclass=_Distribution)
