"""Where the Python tests find what `cargo xtask test` built: the environment it sets, else `target/` after
`cargo xtask bundle`. The one place that names the archives, the systems and the references."""

import os
import pathlib

ROOT = pathlib.Path(__file__).resolve().parents[2]


def _from(variable, *default):
    return pathlib.Path(os.environ.get(variable, ROOT.joinpath(*default)))


CASTER_FMU = str(_from("CASTER_WHEEL_FMU", "target", "fmu", "CasterWheel.fmu"))
# The other archives sit beside the FMI 2.0 caster wheel, wherever that is.
CASTER_FMU3 = str(pathlib.Path(CASTER_FMU).parent / "fmi3" / "CasterWheel.fmu")
STRUT_FMU = str(pathlib.Path(CASTER_FMU).with_name("Strut.fmu"))
STRUT_FMU3 = str(pathlib.Path(CASTER_FMU).parent / "fmi3" / "Strut.fmu")
SYSTEM_DIR = _from("STRUT_CASTER_DIR", "target", "systems", "strut_caster")
SSP = _from("STRUT_CASTER_SSP", "target", "systems", "StrutCaster.ssp")
TROLLEY_DIR = _from("TROLLEY_CASTERS_DIR", "target", "systems", "trolley_casters")
TROLLEY_SSP = _from("TROLLEY_CASTERS_SSP", "target", "systems", "TrolleyCasters.ssp")
TROLLEY_REFERENCE = _from("TROLLEY_REFERENCE", "target", "cosim", "trolley-reference.json")
CAR_TRAILER_DIR = _from("CAR_TRAILER_DIR", "target", "systems", "car_trailer")
CAR_TRAILER_SSP = _from("CAR_TRAILER_SSP", "target", "systems", "CarTrailer.ssp")
CAR_TRAILER_REFERENCE = _from("CAR_TRAILER_REFERENCE", "target", "cosim", "car_trailer-reference.json")
COSIM_REFERENCE = _from("COSIM_REFERENCE", "target", "cosim", "accuracy.csv")
SWEEP_REFERENCE = str(_from("SWEEP_REFERENCE", "target", "sweep", "test-reference.json"))

TROLLEY_FMU = str(pathlib.Path(CASTER_FMU).with_name("Trolley.fmu"))
TROLLEY_FMU3 = str(pathlib.Path(CASTER_FMU).parent / "fmi3" / "Trolley.fmu")

CAR_FMU = str(pathlib.Path(CASTER_FMU).with_name("Car.fmu"))
CAR_FMU3 = str(pathlib.Path(CASTER_FMU).parent / "fmi3" / "Car.fmu")

ARCHIVES = [CASTER_FMU, CASTER_FMU3, STRUT_FMU, STRUT_FMU3, TROLLEY_FMU, TROLLEY_FMU3, CAR_FMU, CAR_FMU3]
