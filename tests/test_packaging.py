"""The wheel carries the MJCF, the shipped plans, the sample recording and the cart-pole's
firmware: build it, install it into a throwaway venv, load every model, every plan and the
recording, and read the firmware's header."""

from __future__ import annotations

import os
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

from pendsim import assets, rigs

ROOT = Path(__file__).resolve().parent.parent

PROBE = """
import sys
from pathlib import Path
root = Path(sys.argv[1]).resolve()
assert all(Path(p or ".").resolve() != root for p in sys.path), "checkout on sys.path"
import pendsim
from pendsim import assets, rigs
here = Path(pendsim.__file__).resolve()
assert root not in here.parents, f"pendsim imported from the checkout: {here}"
assert assets.models_dir() == here.parent / "models", assets.models_dir()
from pendsim.planning import read_plan
for name, module in rigs.RIGS.items():
    model = module.build_model()
    plans = [len(read_plan(module, spec.name).time) for spec in rigs.get(name).plans]
    print(name, model.nq, model.nu, *plans)
from pendsim import recordings
sample = here.parent / "rigs" / "unam_double_pendulum" / "recordings" / "sample.csv"
print("recording", len(recordings.read_recording("unam_double_pendulum", sample).time))
from pendsim import firmware
assert firmware.source_dir() == here.parent / "_firmware" / "cartpole", firmware.source_dir()
print("firmware", firmware.header()["PERIOD_CYCLES"])
"""


def test_checkout_finds_the_models():
    assert (assets.models_dir() / "cartpole.xml").is_file()
    with pytest.raises(FileNotFoundError, match=r"model file 'nope.xml' not found; available: "):
        assets.model_path("nope.xml")


@pytest.mark.slow
def test_installed_wheel_loads_every_model(tmp_path):
    dist = tmp_path / "dist"
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "--no-deps",
            "--no-build-isolation",
            "-q",
            "-w",
            str(dist),
            str(ROOT),
        ],
        check=True,
        capture_output=True,
    )
    (wheel,) = dist.glob("pendsim-*.whl")
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    python = venv / "bin" / "python"
    subprocess.run(
        [str(python), "-m", "pip", "install", "-q", "--no-deps", "--no-index", str(wheel)],
        check=True,
        capture_output=True,
    )
    # The dependencies come from this environment's site-packages, put on PYTHONPATH so its
    # .pth files (the editable install's pointer to the checkout among them) are not read.
    env = {**os.environ, "PYTHONPATH": sysconfig.get_paths()["purelib"]}
    env.pop("PYTHONHOME", None)
    result = subprocess.run(
        [str(python), "-c", PROBE, str(ROOT)],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        check=False,
    )
    assert result.returncode == 0, result.stderr
    *lines, recording, firmware = result.stdout.splitlines()
    assert [line.split()[0] for line in lines] == list(rigs.RIGS)
    # every shipped plan read from the installed package: at least one per rig
    assert all(len(line.split()) >= 4 for line in lines)
    # and the sample recording, whole (3 s at the UNAM rig's 5 ms)
    assert recording == "recording 600"
    # and the firmware's sources, their header read as pendsim reads it (1 kHz at 16 MHz)
    assert firmware == "firmware 16000U"
