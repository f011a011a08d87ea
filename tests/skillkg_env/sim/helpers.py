"""Shared object specs and checks for the simulation tests."""

from __future__ import annotations

import mujoco

from skillkg_env.sim import ObjectSpec, ParticleSpec

WHITE = (0.92, 0.92, 0.92, 1.0)
BROWN = (0.40, 0.25, 0.12, 1.0)
WATER = (0.35, 0.55, 0.90, 1.0)
STEEL = (0.70, 0.72, 0.75, 1.0)

CUP = ObjectSpec("cup", "cup", (0.075, 0.075, 0.095), 0.25, WHITE, "production_area")
COFFEE = ObjectSpec(
    "coffee",
    "jar",
    (0.075, 0.075, 0.11),
    0.3,
    BROWN,
    "material_area_1",
    particles=ParticleSpec(20, 0.006, BROWN, "powder", 400.0),
)
KETTLE = ObjectSpec(
    "kettle",
    "kettle",
    (0.07, 0.07, 0.16),
    0.8,
    STEEL,
    "material_area_2",
    particles=ParticleSpec(20, 0.006, WATER, "liquid"),
)
SPOON = ObjectSpec("spoon", "spoon", (0.14, 0.03, 0.012), 0.02, STEEL, "stirring_area")
MAKE_DRINK = (CUP, COFFEE, KETTLE, SPOON)

# Object types whose elements must all carry a name, with their counts in the model.
NAMED = {
    mujoco.mjtObj.mjOBJ_BODY: "nbody",
    mujoco.mjtObj.mjOBJ_JOINT: "njnt",
    mujoco.mjtObj.mjOBJ_GEOM: "ngeom",
    mujoco.mjtObj.mjOBJ_SITE: "nsite",
    mujoco.mjtObj.mjOBJ_ACTUATOR: "nu",
    mujoco.mjtObj.mjOBJ_CAMERA: "ncam",
    mujoco.mjtObj.mjOBJ_LIGHT: "nlight",
    mujoco.mjtObj.mjOBJ_MATERIAL: "nmat",
    mujoco.mjtObj.mjOBJ_TEXTURE: "ntex",
    mujoco.mjtObj.mjOBJ_EQUALITY: "neq",
    mujoco.mjtObj.mjOBJ_EXCLUDE: "nexclude",
    mujoco.mjtObj.mjOBJ_KEY: "nkey",
}


def unnamed_elements(model: mujoco.MjModel) -> list[str]:
    """'<type> <id>' for every element without a name (the world body excepted)."""
    missing = []
    for kind, count in NAMED.items():
        for i in range(getattr(model, count)):
            if kind == mujoco.mjtObj.mjOBJ_BODY and i == 0:
                continue
            if not mujoco.mj_id2name(model, kind, i):
                missing.append(f"{kind.name} {i}")
    return missing


def warnings(data: mujoco.MjData) -> dict[str, int]:
    return {
        mujoco.mjtWarning(i).name: data.warning[i].number
        for i in range(len(data.warning))
        if data.warning[i].number
    }


def step_seconds(model: mujoco.MjModel, data: mujoco.MjData, seconds: float) -> None:
    for _ in range(round(seconds / model.opt.timestep)):
        mujoco.mj_step(model, data)


def without_sleep(model: mujoco.MjModel, data: mujoco.MjData) -> None:
    """Disable sleeping and reset to ``home``, so a test exercises every body's dynamics."""
    model.opt.enableflags &= ~int(mujoco.mjtEnableBit.mjENBL_SLEEP)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    mujoco.mj_forward(model, data)
