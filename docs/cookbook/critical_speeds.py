"""The straight line's critical speeds for your own parameters, with the tyre given by physical quantities: the
brush model's cornering stiffness, sliding force, contact half-length and relaxation length (tyre_input = 1). The
FMU reports them as the calculated parameters V_hopf_lower and V_hopf_upper after the parameters are set."""

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Model

from _paths import CASTER_FMU

MY_TYRE = dict(C_alpha=220.0, F_slide=160.0, a=0.035, sigma=0.14)
MY_CASTER = dict(d_t=0.4, l=0.08, l_C=0.08)


def critical_speeds(fmu=CASTER_FMU, tyre=MY_TYRE, caster=MY_CASTER):
    md = read_model_description(fmu)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    model = FMU2Model(guid=md.guid, unzipDirectory=extract(fmu), modelIdentifier="CasterWheel",
                      instanceName="speeds")
    model.instantiate()
    model.setupExperiment(startTime=0.0)
    model.enterInitializationMode()
    model.setInteger([vr["tyre_input"]], [1])
    reals = dict(tyre, **caster)
    model.setReal([vr[n] for n in reals], list(reals.values()))
    lower, upper = model.getReal([vr["V_hopf_lower"], vr["V_hopf_upper"]])
    model.freeInstance()
    return lower, upper


def main(fmu=CASTER_FMU):
    lower, upper = critical_speeds(fmu)
    print(f"straight towing shimmies between {lower:.4f} and {upper:.4f} m/s")
    return lower, upper


if __name__ == "__main__":
    main()
