"""Couple the project's FMUs, or your own pair, from Python: `System` (from an OSP or SSP file, or
`system.car_trailer`), `Master` with the Rust master's schemes, the straight line's stability of the coupled Model
Exchange FMUs (`stability`), the trailer parameter sets (`parameters`), ISO 9815's tests (`iso9815`) and manoeuvres
with the car's speed driven (`manoeuvres`).
`python -m casterwheel --help` lists the command line."""

from .master import SCHEMES, Master, Scheme
from .parameters import CARAVAN, TRAILER, ParameterSetError, trailer_values
from .system import HITCH, LOADS_MODEL, Simulator, System, car_trailer, fmu_paths, read_ssv

__all__ = ["CARAVAN", "HITCH", "LOADS_MODEL", "Master", "ParameterSetError", "SCHEMES", "Scheme", "Simulator",
           "System", "TRAILER", "car_trailer", "fmu_paths", "read_ssv", "trailer_values"]
