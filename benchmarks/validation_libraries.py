#!/usr/bin/env python3
"""What validating a study costs a command's start, by validation library (issue 22): the
library's import, building a schema shaped like a pads system (MODELS models of FIELDS
bounded numbers each, nested under one root: 63 models, as many as a warm ``pads budget``
builds, with about 490 fields) and validating one document of it, each in a fresh process
after numpy and yaml are imported, against u (``python -c "import numpy, yaml"``) measured
before each run.

pydantic is what pads uses; msgspec (not a pads dependency: ``pip install msgspec`` to run
its row) is measured as the alternative whose import and class creation are a fraction of
pydantic's.
Usage: .venv/bin/python benchmarks/validation_libraries.py [--repeat N]
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import subprocess
import sys
import time

MODELS, FIELDS = 62, 8
COMMON = f"""
import time, numpy, yaml
t0 = time.perf_counter()
MODELS, FIELDS = {MODELS}, {FIELDS}
document = {{f"s{{i}}": {{f"f{{j}}": 2.0 for j in range(FIELDS)}} for i in range(MODELS)}}
"""
LIBRARIES = {
    "pydantic": COMMON
    + """
from typing import Annotated
from pydantic import BaseModel, ConfigDict, Field, create_model
t1 = time.perf_counter()
Positive = Annotated[float, Field(gt=0)]
class Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)
fields = {f"f{j}": (Positive, 1.0) for j in range(FIELDS)}
leaves = [create_model(f"M{i}", __base__=Strict, **fields) for i in range(MODELS)]
sections = {f"s{i}": (m, m()) for i, m in enumerate(leaves)}
Root = create_model("Root", __base__=Strict, **sections)
t2 = time.perf_counter()
Root.model_validate(document)
t3 = time.perf_counter()
print(t1 - t0, t2 - t1, t3 - t2)
""",
    "msgspec": COMMON
    + """
from typing import Annotated
import msgspec
t1 = time.perf_counter()
Positive = Annotated[float, msgspec.Meta(gt=0)]
def struct(name, fields):
    return msgspec.defstruct(name, fields, forbid_unknown_fields=True, frozen=True)
fields = [(f"f{j}", Positive, 1.0) for j in range(FIELDS)]
leaves = [struct(f"M{i}", fields) for i in range(MODELS)]
sections = [(f"s{i}", m, msgspec.field(default_factory=m)) for i, m in enumerate(leaves)]
Root = struct("Root", sections)
t2 = time.perf_counter()
msgspec.convert(document, Root)
t3 = time.perf_counter()
print(t1 - t0, t2 - t1, t3 - t2)
""",
}


def wall(code: str) -> tuple[float, str]:
    t0 = time.perf_counter()
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return time.perf_counter() - t0, done.stdout


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeat", type=int, default=7)
    args = parser.parse_args()
    print(f"load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    print(f"{MODELS} models of {FIELDS} bounded numbers under one root; minimum of {args.repeat}")
    print(
        f"{'library':10s} {'import':>8s} {'build':>8s} {'validate':>9s} {'process':>8s} {'u':>7s}"
    )
    for name, code in LIBRARIES.items():
        if importlib.util.find_spec(name) is None:
            print(f"{name:10s} not installed")
            continue
        units, runs = [], []
        for _ in range(args.repeat):
            units.append(wall("import numpy, yaml")[0])
            seconds, out = wall(code)
            runs.append((seconds, *map(float, out.split())))
        u = min(units)
        total, imp, build, check = (min(r[k] for r in runs) for k in range(4))
        print(
            f"{name:10s} {imp * 1e3:6.1f}ms {build * 1e3:6.1f}ms {check * 1e3:7.2f}ms"
            f" {total / u:6.2f}u {u:6.3f}s"
        )
    print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
