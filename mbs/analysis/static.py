"""Static equilibrium under gravity, with the checks a reader wants: weight against tyre loads."""

from __future__ import annotations

from mbs.constants import GRAVITY_M_S2 as G


def total_mass_kg(mbs) -> float:
    m = 0.0
    for i in range(mbs.systemData.NumberOfObjects()):
        o = mbs.GetObject(i)
        if "nodeNumber" in o and ("mass" in o or "physicsMass" in o):
            m += float(o.get("physicsMass", o.get("mass")))
        elif o["objectType"] == "FFRFreducedOrder":       # a flexible body: its total mass
            m += float(o["mass"])
    return m


def static(model, settings) -> dict:
    model.equilibrium(settings)
    values = model.read_static()
    model.static_values = values
    tyres = {k.removeprefix("tyre_").removesuffix("_force_N"): v for k, v in values.items()
             if (k.startswith("tyre_") and k.endswith("_force_N") or k.endswith("_tyre_force_N"))
             and "_longitudinal" not in k}    # the vertical loads only
    mass = total_mass_kg(model.mbs) + model.unlisted_mass_kg
    return {"model": model.name, "total_weight_N": mass * G, "tyre_loads_N": tyres,
            "tyre_load_sum_N": sum(tyres.values()),
            "displacements_m": {k: v for k, v in values.items() if k.endswith("_z_m")}}
