"""The output interval: unless told otherwise FMPy picks one from the stop time, 0.064 s for the default
experiment's 40 s (626 rows), some 14 samples a shimmy period. For the shape of the oscillation ask for a finer
grid; the FMU's own monitors (shimmy_amplitude, shimmy_period) do not depend on the grid."""

from fmpy import simulate_fmu

from _paths import CASTER_FMU


def samples_per_period(result):
    period = result["shimmy_period"][-1]
    return period / (result["time"][1] - result["time"][0])


def main(fmu=CASTER_FMU):
    coarse = simulate_fmu(fmu, output=["psi", "shimmy_period", "shimmy_amplitude"])
    fine = simulate_fmu(fmu, output_interval=1e-3, output=["psi", "shimmy_period", "shimmy_amplitude"])
    for name, r in (("default", coarse), ("1 ms", fine)):
        print(f"{name}: {len(r)} rows, {samples_per_period(r):.0f} samples a period, "
              f"largest |psi| recorded {abs(r['psi']).max():.4f} rad, shimmy_amplitude {r['shimmy_amplitude'][-1]:.4f} rad")
    return coarse, fine


if __name__ == "__main__":
    main()
