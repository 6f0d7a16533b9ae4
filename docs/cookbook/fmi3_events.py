"""FMI 3.0 Co-Simulation that stops at each event: with `early_return_allowed`, each step returns at the tyre's
switching events (qL = 0, |qL| = q_crit) and FMPy records a row there; `use_event_mode` alone changes nothing."""

import numpy as np
from fmpy import simulate_fmu

from _paths import CASTER_FMU3


def main(fmu=CASTER_FMU3):
    plain = simulate_fmu(fmu, output=["qL", "regime"])
    events = simulate_fmu(fmu, use_event_mode=True, early_return_allowed=True, output=["qL", "regime"])
    # The rows the events add: where time does not lie on the output grid.
    grid = np.isin(events["time"], plain["time"])
    print(f"{len(plain)} rows without events, {len(events)} with them: {np.count_nonzero(~grid)} event rows")
    return plain, events, events[~grid]


if __name__ == "__main__":
    main()
