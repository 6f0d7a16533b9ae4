"""The Python package (python/casterwheel) on the bundled archives: its master against the Rust master on the same
system (each of the four schemes, 1e-9 at 3 s), its order against the monolithic model, the OSP and SSP readers
alike, the straight line's stability from the Model Exchange FMUs against `systems::car_trailer` for the default
trailer and the caravan (1e-6 in the snaking speed), the trailer parameter sets (the shipped .ssv is the bundled
system's binding; a half-applied set is refused), and the command line.

The Rust figures come from `target/cosim/car_trailer-reference.json` (`cargo run --example car_trailer --
--reference`, which `cargo xtask test` runs first).
"""

import json
import math
import pathlib
import subprocess
import sys

import pytest

from casterwheel import CARAVAN, SCHEMES, TRAILER, Master, ParameterSetError, System, car_trailer, trailer_values
from casterwheel import stability
from casterwheel.system import read_ssv
from packaged import CAR_FMU, CAR_TRAILER_DIR, CAR_TRAILER_REFERENCE, CAR_TRAILER_SSP, CASTER_FMU, ROOT

COMPARED = [("car", "X"), ("car", "Y"), ("car", "phi"), ("car", "r"), ("trailer", "psi")]


def reference():
    with open(CAR_TRAILER_REFERENCE) as f:
        return json.load(f)


def cosimulate(system, scheme, h, t_end):
    """COMPARED at t_end, the car's steer held at 0 (set at every step, as the Rust run does)."""
    with Master(system, scheme) as master:
        delta = master.probe("car", "delta")
        probes = [master.probe(*c) for c in COMPARED]
        for k in range(int(round(t_end / h))):
            master.set_input(delta, 0.0, 0.0)
            master.advance_to((k + 1) * h)
        return [master.value(p) for p in probes]


def osp():
    return System.from_osp(CAR_TRAILER_DIR / "OspSystemStructure.xml")


@pytest.mark.parametrize("name", list(SCHEMES))
def test_each_scheme_is_the_rust_master_s_to_1e_9(name):
    ref = reference()
    got = cosimulate(osp(), SCHEMES[name], 1e-3, ref["t"])
    want = ref["own_master_1ms"][name]
    for g, w, (s, v) in zip(got, want, COMPARED):
        assert abs(g - w) < 1e-9 * max(1.0, abs(w)), (s, v, g, w)


def test_the_ssp_archive_reads_as_the_osp_file_does():
    a, b = osp(), System.from_ssp(CAR_TRAILER_SSP)
    assert [(s.name, s.initial_values) for s in a.simulators] == [(s.name, s.initial_values) for s in b.simulators]
    assert sorted(a.connections) == sorted(b.connections) and a.step == b.step == 1e-3
    ref = reference()
    assert cosimulate(b, SCHEMES["Jacobi, held, loop delayed"], 1e-3, ref["t"]) == pytest.approx(
        ref["own_master_1ms"]["Jacobi, held, loop delayed"], abs=1e-12)


def test_extrapolated_with_the_loop_solved_it_converges_to_the_monolithic_model_at_order_2():
    ref = reference()
    mono = ref["monolithic"]
    scheme = SCHEMES["Jacobi, extrapolated, loop solved"]
    errors = []
    for h in (4e-3, 2e-3, 1e-3):
        got = cosimulate(osp(), scheme, h, ref["t"])
        errors.append(max(abs(got[2] - mono[2]), abs(got[4] - mono[4])))
    orders = [math.log2(errors[0] / errors[1]), math.log2(errors[1] / errors[2])]
    assert abs(orders[1] - 2.0) < 0.25, (errors, orders)
    # Held, the loop delayed: first order, 300 times the error at 1 ms (measured 5.6e-5 against 1.6e-7 rad).
    held = cosimulate(osp(), SCHEMES["Jacobi, held, loop delayed"], 1e-3, ref["t"])
    assert max(abs(held[2] - mono[2]), abs(held[4] - mono[4])) > 30 * errors[2]


def test_the_shipped_caravan_is_the_one_the_monolithic_reference_computed():
    rust = reference()["caravan"]
    for name in ("m", "J_C", "l", "l_C", "a", "sigma"):
        assert CARAVAN[name] == rust[name], name
    # The brush coefficients f1 = C / sigma and f2 = C^2 / (3 muF_z sigma^2) tie C_alpha and F_slide.
    c, f_slide, sigma = CARAVAN["C_alpha"], CARAVAN["F_slide"], CARAVAN["sigma"]
    assert c / sigma == pytest.approx(rust["f1"], rel=1e-14)
    assert c * c / (3 * f_slide * sigma * sigma) == pytest.approx(rust["f2"], rel=1e-14)


@pytest.mark.parametrize("which", ["default", "caravan"])
def test_the_snaking_speed_from_the_model_exchange_fmus_is_the_monolithic_model_s(which):
    trailer = TRAILER if which == "default" else CARAVAN
    u_want, w_want = reference()["snaking"][which]
    result = stability.snaking(car_trailer(CAR_FMU, CASTER_FMU, trailer))
    assert abs(result.speed - u_want) < 1e-6, (result.speed, u_want)
    assert abs(result.omega - w_want) < 1e-6, (result.omega, w_want)
    # Per rad of articulation the trailer yaws more than 1 rad, the car about a quarter of it, leading.
    psi, phi = result.shape["trailer.psi"], result.shape["car.phi"]
    assert psi[0] > 1.0 and 0.1 < phi[0] < 0.5 and phi[1] > psi[1]
    # Linearised at the straight line, whatever start the system's runs have.
    if which == "caravan":
        tilted = stability.snaking(car_trailer(CAR_FMU, CASTER_FMU, dict(trailer, psi=0.2)))
        assert abs(tilted.speed - result.speed) < 1e-9


def test_the_neutral_modes_are_left_out_and_the_rest_are_the_relative_state_s_seven():
    lin = stability.linearise(car_trailer(CAR_FMU, CASTER_FMU, TRAILER), {"car": {"u": 20.0}})
    # X and Y drive nothing; the heading's rotation of the whole is the one neutral eigenvalue.
    assert "car.X" not in lin.names and "car.Y" not in lin.names and len(lin.names) == 8
    values, _ = lin.eigen()
    assert len(values) == 7 and values[0].real < 0 < stability.growth(
        car_trailer(CAR_FMU, CASTER_FMU, TRAILER), ("car", "u"), 22.0)


def test_the_shipped_trailer_set_is_the_bundled_system_s_and_half_sets_are_refused():
    bundled = System.from_ssp(CAR_TRAILER_SSP).simulator("trailer").initial_values
    assert read_ssv(ROOT / "python/casterwheel/casterwheel/data/trailer.ssv") == bundled == TRAILER
    for missing, words in [("sigma", "sigma = 0.12"), ("tyre_input", "f1..m4"), ("a", "a = 0.04")]:
        half = {k: v for k, v in TRAILER.items() if k != missing}
        with pytest.raises(ParameterSetError, match=words.replace(".", r"\.")):
            trailer_values(half)
    with pytest.raises(ParameterSetError, match="caster wheel's own"):
        trailer_values(dict(TRAILER, a=0.04, sigma=0.12))
    assert trailer_values(dict(TRAILER, a=0.04, sigma=0.12), allow_caster_tyre=True)["a"] == 0.04
    for name in ("l", "l_C"):
        with pytest.raises(ParameterSetError, match=f"{name} = -1"):
            trailer_values(dict(TRAILER, **{name: -1.0}))
    # The set starts the trailer straight unless it says otherwise.
    assert trailer_values(TRAILER)["psi"] == 0.0 and trailer_values(dict(TRAILER, psi=0.2))["psi"] == 0.2


def snaking_command(*options):
    fmus = str(pathlib.Path(CAR_FMU).parent)
    return subprocess.run([sys.executable, "-m", "casterwheel", "snaking", "--fmus", fmus, *options],
                          capture_output=True, text=True)


def test_the_command_line_gives_the_caravan_s_snaking_speed_and_refuses_a_caster_s_tyre():
    done = snaking_command("--trailer.m", "1500", "--trailer.J_C", "4000", "--trailer.l", "4.0", "--trailer.l_C",
                           "3.7", "--trailer.C_alpha", "70000", "--trailer.F_slide", "14000")
    assert done.returncode == 0, done.stderr
    speed = float(done.stdout.split("snaking speed ")[1].split(" m/s")[0])
    assert abs(speed - reference()["snaking"]["caravan"][0]) < 1e-4, done.stdout
    bad = snaking_command("--trailer.a", "0.04", "--trailer.sigma", "0.12")
    assert bad.returncode == 2 and "caster wheel's own" in bad.stderr


def test_on_the_large_snaking_the_delayed_loop_diverges_and_the_solved_one_runs_on():
    """The bistable case (0.95 u_crit, the trailer from 0.2 rad, where the large snaking is stable): with the loop
    through the hitch delayed the trailer's loads blow up and its wheel rolls backwards at 13.35 s, as libcosim's
    did; with the loop solved the run goes on onto the large cycle (300 s in docs/vehicle-engineers.md)."""
    u_crit = reference()["snaking"]["default"][0]

    def run(name, t_end):
        system = osp()
        system.set_initial("car", "u", 0.95 * u_crit)
        system.set_initial("trailer", "psi", 0.2)
        with Master(system, SCHEMES[name]) as master:
            f_y = master.probe("trailer", "F_y")
            peak = 0.0
            try:
                for k in range(int(round(t_end / 1e-3))):
                    master.advance_to((k + 1) * 1e-3)
                    peak = max(peak, abs(master.value(f_y)))
            except Exception as e:
                return master.time, peak, str(e)
            return master.time, peak, None

    t, peak, error = run("Jacobi, held, loop delayed", 14.0)
    assert 13.0 < t < 14.0 and "discard" in error and peak > 1e6, (t, peak, error)
    t, peak, error = run("Jacobi, extrapolated, loop solved", 20.0)
    assert error is None and t == pytest.approx(20.0) and peak < 5e3, (t, peak, error)
