"""Work in progress (issue 15): the FMI 3.0 modelDescription that `cargo xtask fmi3-xml` generates from the FMI 2.0
one validates against the FMI 3.0 schema that fmpy ships, and fmpy's model-structure checks accept it."""

import os
import pathlib
import subprocess

from fmpy import read_model_description

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_the_generated_fmi3_model_description_validates(tmp_path):
    xml = subprocess.run(
        [os.environ.get("CARGO", "cargo"), "xtask", "fmi3-xml"], cwd=ROOT, check=True, capture_output=True, text=True
    ).stdout
    path = tmp_path / "modelDescription.xml"
    path.write_text(xml)
    md = read_model_description(str(path), validate=True, validate_model_structure=True)
    two = read_model_description(str(ROOT / "modelDescription.xml"))
    three = {v.name: v for v in md.modelVariables}
    for v in two.modelVariables:
        assert three[v.name].valueReference == v.valueReference
    assert md.numberOfEventIndicators == two.numberOfEventIndicators
    assert three["regime"].type == "Int32"
    assert three["psi"].type == "Float64"
