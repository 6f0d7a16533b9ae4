"""The bundled coupled system, the caster on its strut, as third-party tools read it:
- the SSD (in the .ssp archive and in the system directory) validates against the SSP 1.0 schema that fmpy ships,
  and says what the OSP file says;
- libcosim runs it from the OSP file and from the SSP archive, with the same result;
- libcosim's fixed-step master is Jacobi with held values: it agrees with the project's own master doing the same
  to round-off, and with the monolithic model within the error the accuracy study measures for its step.

The own master's and the monolithic model's numbers come from `target/cosim/accuracy.csv`, which
`cargo xtask test` writes with `cargo run --example cosim -- ... --reference` before these tests.
"""

import csv
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from fmpy.ssp.ssd import read_ssd, validate_tree
from lxml import etree

import strut_caster

from packaged import COSIM_REFERENCE as REFERENCE, SSP, SYSTEM_DIR
OSP_NS = {"osp": "http://opensimulationplatform.com/MSMI/OSPSystemStructure"}
SSD_NS = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription"}


def reference_rows():
    with open(REFERENCE) as f:
        return {(r["master"], r["h"]): r for r in csv.DictReader(f)}


def test_the_ssd_validates_against_the_ssp_schema_in_the_archive_and_in_the_directory():
    ssd = read_ssd(str(SSP), validate=True)
    assert [c.name for c in ssd.system.elements] == ["caster", "strut"]
    validate_tree(etree.parse(str(SYSTEM_DIR / "SystemStructure.ssd")).getroot(), "SystemStructureDescription.xsd")
    # A broken SSD does fail the check (so the check means something).
    broken = etree.parse(str(SYSTEM_DIR / "SystemStructure.ssd")).getroot()
    broken.find("ssd:System", SSD_NS).set("bogus", "1")
    with pytest.raises(Exception):
        validate_tree(broken, "SystemStructureDescription.xsd")


def test_the_ssd_and_the_osp_file_describe_the_same_connections_and_initial_values():
    osp = ET.parse(SYSTEM_DIR / "OspSystemStructure.xml").getroot()
    osp_connections = {
        tuple((v.get("simulator"), v.get("name")) for v in c.findall("osp:Variable", OSP_NS))
        for c in osp.findall("osp:Connections/osp:VariableConnection", OSP_NS)
    }
    ssd = read_ssd(str(SSP), validate=False)
    ssd_connections = {
        ((c.startElement, c.startConnector), (c.endElement, c.endConnector)) for c in ssd.system.connections
    }
    assert osp_connections == ssd_connections == {
        (("caster", "F_y"), ("strut", "F_y")),
        (("strut", "V_y"), ("caster", "V_y")),
        (("strut", "a_y"), ("caster", "a_y")),
        (("strut", "V"), ("caster", "V")),
    }
    osp_initial = {
        (s.get("name"), i.get("variable"), float(i.find("osp:Real", OSP_NS).get("value")))
        for s in osp.findall("osp:Simulators/osp:Simulator", OSP_NS)
        for i in s.findall("osp:InitialValues/osp:InitialValue", OSP_NS)
    }
    assert osp_initial == {("caster", "psi", 0.01)}
    assert float(osp.find("osp:BaseStepSize", OSP_NS).text) == 1e-3


def test_libcosim_runs_the_osp_file_and_the_ssp_archive_alike():
    osp = strut_caster.from_osp(SYSTEM_DIR).until(strut_caster.T_ACCURACY)
    ssp = strut_caster.from_ssp(SSP, SYSTEM_DIR).until(strut_caster.T_ACCURACY)
    directory = strut_caster.from_ssp(SYSTEM_DIR, SYSTEM_DIR).until(strut_caster.T_ACCURACY)
    assert osp == ssp == directory
    assert abs(osp[1]) > 0.01, "the caster shimmies on its strut"


def test_libcosim_is_jacobi_with_held_values_and_as_accurate_as_the_study_says():
    rows = reference_rows()
    mono = rows[("monolithic", "0")]
    own = rows[("own Jacobi, held", "1e-3")]
    y, psi = strut_caster.from_osp(SYSTEM_DIR).until(strut_caster.T_ACCURACY)
    # The same scheme in two masters: the same numbers, to round-off.
    np.testing.assert_allclose([y, psi], [float(own["y"]), float(own["psi"])], rtol=1e-9)
    error = max(abs(y - float(mono["y"])) / 1e-4, abs(psi - float(mono["psi"])) / 0.1)
    assert error <= 1.01 * float(own["error"]), (error, own["error"])
    assert error > 0.0
