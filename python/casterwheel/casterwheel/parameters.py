"""Trailer parameter sets for the CasterWheel FMU, whole: the shipped ones (`data/*.ssv`, SSP parameter values that
any SSP tool reads too) and a check that refuses a set a user has half applied.

The CasterWheel FMU is a caster wheel by default: its `a` and `sigma` are a caster's 0.04 m and 0.12 m and its tyre
is the f1..m4 polynomial unless `tyre_input` = 1. A trailer set that gives C_alpha and F_slide but forgets
`tyre_input`, `a` or `sigma` runs, on the caster's tyre (the default trailer then snakes at 22.86 instead of
21.93 m/s); `trailer_values` refuses it, naming what is missing.
"""

from __future__ import annotations

from pathlib import Path

from .system import read_ssv

DATA = Path(__file__).parent / "data"

#: The trailer of `target/systems/car_trailer/` and `CarTrailer.ssp` (data/trailer.ssv).
TRAILER = read_ssv(DATA / "trailer.ssv")
#: A caravan: 1500 kg, J_C 4000 kg m2, the axle 4.0 m and G 3.7 m behind the hitch, C 70,000 N/rad,
#: muF_z 14,000 N, the default trailer's a and sigma (data/caravan.ssv).
CARAVAN = read_ssv(DATA / "caravan.ssv")

#: What a trailer set must give: the body, the hitch's spring and damper, and the brush tyre whole.
REQUIRED = ["m", "J_C", "l", "l_C", "k_t", "d_t", "tyre_input", "C_alpha", "F_slide", "a", "sigma"]

#: The CasterWheel's own a and sigma: a caster's contact patch, not a trailer's.
CASTER_A, CASTER_SIGMA = 0.04, 0.12


class ParameterSetError(ValueError):
    """A trailer set that the FMU would run, but not as the trailer the user meant."""


def trailer_values(trailer: dict, *, allow_caster_tyre: bool = False, start_straight: bool = True) -> dict:
    """The CasterWheel FMU's initial values for the trailer set `trailer`, checked: every name of `REQUIRED`
    given, `tyre_input` = 1 (the brush tyre by C_alpha, F_slide, a and sigma), l and l_C positive (the axle and
    the centre of gravity behind the hitch), and a and sigma not the caster's own defaults unless
    `allow_caster_tyre`. With `start_straight`, psi starts at 0 unless the set gives it (the FMU's own start is
    0.01 rad: every manoeuvre would begin with a trailer angle)."""
    missing = [k for k in REQUIRED if k not in trailer]
    if missing:
        hint = ""
        if "tyre_input" in missing:
            hint += " Without tyre_input = 1 the FMU keeps the caster's f1..m4 tyre and ignores C_alpha and F_slide."
        if "a" in missing or "sigma" in missing:
            hint += (f" Without a and sigma it keeps the caster's a = {CASTER_A} m and sigma = {CASTER_SIGMA} m"
                     " (the default trailer then snakes at 22.86 m/s instead of 21.93).")
        raise ParameterSetError(f"the trailer set lacks {', '.join(missing)}.{hint} Start from "
                                "casterwheel.parameters.TRAILER (or data/trailer.ssv) and change what differs.")
    if trailer["tyre_input"] != 1:
        raise ParameterSetError(f"tyre_input = {trailer['tyre_input']!r}: a trailer's tyre is the brush model "
                                "(tyre_input = 1, by C_alpha, F_slide, a and sigma)")
    for name in ("l", "l_C", "m", "J_C", "C_alpha", "F_slide", "a", "sigma"):
        if not trailer[name] > 0:
            raise ParameterSetError(f"{name} = {trailer[name]!r}: a trailer's {name} must be > 0"
                                    + (" (the axle and the centre of gravity lie behind the hitch)"
                                       if name in ("l", "l_C") else ""))
    if (trailer["a"], trailer["sigma"]) == (CASTER_A, CASTER_SIGMA) and not allow_caster_tyre:
        raise ParameterSetError(f"a = {CASTER_A} m and sigma = {CASTER_SIGMA} m are the caster wheel's own "
                                "contact patch and relaxation length, not a trailer tyre's; pass "
                                "allow_caster_tyre=True if you mean them")
    values = dict(trailer)
    if start_straight:
        values.setdefault("psi", 0.0)
    return values
