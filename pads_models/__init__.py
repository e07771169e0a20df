"""pads_models: the PADS library (NASA/TRW Precision Attitude Determination System report).

Models and analyses as functions of arrays and typed parameters, SI units inside.  No file
I/O of results, no printing: usable from a notebook without the CLI.
"""

__version__ = "0.1.0"
