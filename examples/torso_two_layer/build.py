"""Build two_layer_torso.fmu (FMI 2.0 co-simulation, pythonfmu) next to this file, or in --out.

    .venv/bin/python examples/torso_two_layer/build.py [--out DIR]

The pad positions and normals and the reference pose (the home pose) come from spinexo's
defaults (spinexo.fmus.pads, spinexo/model/data/default_sgp.toml) and go into the FMU as
resources/pads.json, the defaults of its parameters.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
SCRIPT = HERE / "two_layer_torso.py"


def build(out_dir: str | Path = HERE) -> Path:
    from pythonfmu import FmuBuilder

    from spinexo.fmus.pads import default_pads
    from spinexo.model import SGP

    positions, normals = default_pads()
    defaults = {"pad_position": positions.tolist(), "pad_normal": normals.tolist(),
                "reference_pose": SGP.default().home_pose.tolist()}
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="two-layer-torso-") as tmp:
        pads = Path(tmp) / "pads.json"
        pads.write_text(json.dumps(defaults, indent=2), encoding="utf-8")
        saved = list(sys.path)
        try:
            return FmuBuilder.build_FMU(SCRIPT, dest=out_dir / "two_layer_torso.fmu", project_files=[pads])
        finally:
            sys.path[:] = saved
            sys.modules.pop(SCRIPT.stem, None)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(HERE), help="folder for two_layer_torso.fmu")
    print(f"wrote {build(parser.parse_args(argv).out)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
