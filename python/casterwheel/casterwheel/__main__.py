"""`python -m casterwheel`: the snaking speed of a car-trailer combination from parameter values on the command
line, and a co-simulation of any OSP or SSP system.

    python -m casterwheel snaking --trailer.m 1500 --trailer.J_C 4000 --trailer.l 4.0 --trailer.l_C 3.7 \\
        --trailer.C_alpha 70000 --trailer.F_slide 14000
    python -m casterwheel snaking --caravan --car.m 1900
    python -m casterwheel run target/systems/CarTrailer.ssp --stop 10 --scheme solved --print trailer.psi_rel
"""

from __future__ import annotations

import argparse
import sys

from . import stability
from .master import Master, Scheme
from .parameters import CARAVAN, TRAILER, ParameterSetError
from .system import System, car_trailer, fmu_paths

SCHEMES = {
    "delayed": Scheme("jacobi", False, False),
    "solved": Scheme("jacobi", True, True),
    "gauss-seidel": Scheme("gauss-seidel", False, False),
    "gauss-seidel-solved": Scheme("gauss-seidel", True, True),
}


def _values(pairs, prefix):
    """{name: value} from the `--prefix.name value` options."""
    out = {}
    for key, value in pairs:
        if key.startswith(prefix + "."):
            name = key[len(prefix) + 1:]
            out[name] = float(value)
    return out


def _split(argv):
    """The `--car.X v` and `--trailer.X v` pairs, and the rest for argparse."""
    pairs, rest, i = [], [], 0
    while i < len(argv):
        a = argv[i]
        if a.startswith(("--car.", "--trailer.")):
            key, _, value = a[2:].partition("=")
            if not value:
                if i + 1 >= len(argv):
                    raise SystemExit(f"{a} needs a value")
                value, i = argv[i + 1], i + 1
            pairs.append((key, value))
        else:
            rest.append(a)
        i += 1
    return pairs, rest


def snaking(args, pairs) -> int:
    trailer = dict(CARAVAN if args.caravan else TRAILER)
    trailer.update(_values(pairs, "trailer"))
    car = _values(pairs, "car")
    car_fmu, trailer_fmu = fmu_paths(args.fmus)
    try:
        system = car_trailer(car_fmu, trailer_fmu, trailer, car)
    except ParameterSetError as e:
        print(f"casterwheel: {e}", file=sys.stderr)
        return 2
    result = stability.snaking(system, lo=args.lo, hi=args.hi)
    if result is None:
        print(f"the straight line is stable from {args.lo} to {args.hi} m/s")
        return 0
    print(f"snaking speed {result.speed:.4f} m/s ({result.speed * 3.6:.1f} km/h), "
          f"{result.omega:.4f} rad/s = {result.frequency:.4f} Hz")
    print("the snaking mode per rad of articulation (psi - phi): magnitude, phase")
    for name, (magnitude, phase) in result.shape.items():
        print(f"  {name:<16} {magnitude:9.4f} {phase:+7.1f} deg")
    return 0


def run(args, pairs) -> int:
    system = System.from_ssp(args.system) if args.system.endswith((".ssp", ".ssd")) else System.from_osp(args.system)
    for key, value in pairs:
        simulator, _, name = key.partition(".")
        system.set_initial(simulator, name, float(value))
    h = args.step or system.step or 1e-3
    with Master(system, SCHEMES[args.scheme]) as master:
        probes = [(p, master.probe(*p.split(".", 1))) for p in args.print]
        every = max(1, int(round(args.every / h))) if args.every else None
        print("time," + ",".join(p for p, _ in probes))
        steps = int(round(args.stop / h))
        for k in range(1, steps + 1):
            master.advance_to(system.start + k * h)
            if (every and k % every == 0) or k == steps:
                print(f"{master.time:.6g}," + ",".join(f"{master.value(q):.12g}" for _, q in probes))
    return 0


def main(argv=None) -> int:
    pairs, rest = _split(sys.argv[1:] if argv is None else argv)
    parser = argparse.ArgumentParser(prog="python -m casterwheel", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    s = sub.add_parser("snaking", help="the snaking speed, frequency and mode of a car and trailer "
                                       "(--car.NAME VALUE and --trailer.NAME VALUE set parameters)")
    s.add_argument("--fmus", help="the folder with Car.fmu and CasterWheel.fmu (default: target/fmu)")
    s.add_argument("--caravan", action="store_true", help="start from the caravan's set instead of the trailer's")
    s.add_argument("--lo", type=float, default=1.0, help="the lowest speed searched, m/s")
    s.add_argument("--hi", type=float, default=60.0, help="the highest speed searched, m/s")
    r = sub.add_parser("run", help="co-simulate an OSP or SSP system (--SIMULATOR.NAME VALUE sets initial values "
                                   "of car and trailer)")
    r.add_argument("system", help="OspSystemStructure.xml, a .ssp archive or a .ssd")
    r.add_argument("--stop", type=float, default=10.0)
    r.add_argument("--step", type=float, help="the communication step (default: the file's)")
    r.add_argument("--scheme", choices=sorted(SCHEMES), default="solved")
    r.add_argument("--print", nargs="+", default=["trailer.psi_rel"], metavar="SIMULATOR.VARIABLE")
    r.add_argument("--every", type=float, help="print every this many seconds (default: the end only)")
    args = parser.parse_args(rest)
    return snaking(args, pairs) if args.command == "snaking" else run(args, pairs)


if __name__ == "__main__":
    sys.exit(main())
