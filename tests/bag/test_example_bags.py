"""The example recordings in bags/ were made by the physics code of this checkout
(bags/README.md promises `vsim resim` reports zero deviation on them): their metadata's
physics hash is the current one. After a change to core/, sim/, the vehicles or the
tyres, regenerate them (python -m vehicle_sim.tools.examples --out-dir DIR from a clean
tree, then copy DIR/*.mcap to bags/)."""
from pathlib import Path

import pytest

from vehicle_sim.bag import BagReader, physics_hash
from vehicle_sim.tools.resim import recording_metadata

BAGS = Path(__file__).resolve().parents[2] / "bags"
FILES = sorted(BAGS.glob("*.mcap"))


def test_every_example_is_shipped():
    from vehicle_sim.tools import examples

    assert sorted(p.stem for p in FILES) == sorted(examples.EXAMPLES)


@pytest.mark.parametrize("path", FILES, ids=[p.stem for p in FILES])
def test_an_example_recording_was_made_by_the_current_physics(path):
    meta = recording_metadata(BagReader(str(path)))
    assert meta["physics_hash"] == physics_hash(), (
        f"{path.name} was recorded by other physics code: regenerate the examples (bags/README.md)")
