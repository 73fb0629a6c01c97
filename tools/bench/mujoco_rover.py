#!/usr/bin/env python3
"""MuJoCo (MJCF) model of the MER-class rover, generated from
``models/rover/mer.toml`` (read with tomllib: no number of the rover is
written here by hand), for the side-by-side benchmark
``tools/bench/rover_vs_mujoco.py`` (issue 10, item 1).

What the MJCF holds, and how it maps onto our rover (crates/rover):

* **Bodies** — chassis (free joint), two rockers, two bogies, six wheels,
  with mer.toml's masses and principal inertias (about each centre of mass,
  axes of the body's own frame, as crates/rover/src/kin.rs uses them) and the
  level-pose geometry of ``crates/rover/src/kin.rs::level_side`` (seed 000's
  rocker-bogie: each rocker arm at gamma/2 from the downward vertical, each
  bogie arm at beta/2). Only wheel geoms collide; the other geoms are visual.
* **Differential** — MuJoCo has no differential joint. Each rocker gets its
  own hinge about +y and an equality constraint couples them:
  ``<joint joint1="rocker_right" joint2="rocker_left" polycoef="0 -1 0 0 0">``,
  i.e. q_R = -q_L (seed 002 section 5: the rockers turn by +delta and -delta).
  The constraint is soft (MuJoCo's default solref/solimp). Our
  ``damping.differential`` acts on delta-dot; two hinges with half of it each
  dissipate the same power (d/2 * 2 * delta-dot^2).
* **Bogie and wheel bearings** — hinge damping ``damping.bogie``,
  ``damping.wheel``. Steering joints are not modelled (the benchmark drives
  straight; our FMU's steering inputs stay at 0).
* **Motors** — mer.toml's speed controller is PI with a torque limit:
  tau = clamp(kp*e + ki*integral(e), +-torque_limit), e = omega_cmd - omega.
  MuJoCo's ``velocity`` actuator is P only; we add an ``intvelocity`` actuator
  (force = kp_int*(integral(omega_cmd) - q) = ki*integral(e) when the joint
  angle q and the activation start equal) on the same joint, so the law is the
  same PI. The sum is clamped by the joint's ``actuatorfrcrange`` to
  +-torque_limit. One difference remains: our integrator stops while the
  motor saturates (anti-windup), MuJoCo's keeps integrating.
* **Contact** — MuJoCo's soft contact with its default solref (0.02 s time
  constant, damping ratio 1) and solimp: we do NOT map our spring-damper
  (contact.stiffness/damping) onto it (MuJoCo's contact is an acceleration-
  level constraint; a robotics user keeps the defaults). Friction: MuJoCo's
  Coulomb cone (pyramidal, condim 3) with mu = mer.toml's ``contact.friction``
  (0.5, the FMU's coulomb mu); torsional/rolling friction off (condim 3).
* **Terrain** — ``flat``: a plane at z = 0; ``sinusoid``: z = A*sin(2*pi*x/L)
  (the FMU's terrain.profile = sinusoid, crates/terrain), as an ``hfield``
  sampled every ``hfield_dx`` (default 1 cm, max interpolation error
  A*(1 - cos(pi*dx/L)) = 1e-5 m at A = 2 cm, L = 1 m) along x, 11 rows across.
* **Integrator** — ``implicitfast`` (MuJoCo's recommendation for velocity
  actuators: the kv term is integrated implicitly; with the default
  semi-implicit Euler, kv = 20 N m s/rad on a 0.05 kg m^2 wheel is unstable
  above 2 * 0.05 / 20 = 5 ms).

usage: .venv/bin/python tools/bench/mujoco_rover.py [--terrain flat|sinusoid]
       [--timestep 0.002] [-o rover.xml]
"""
from __future__ import annotations

import argparse
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
MER_TOML = ROOT / "models" / "rover" / "mer.toml"

#: Wheel names in the order of the FMU's outputs (crates/rover-fmu).
WHEELS = ["left_front", "left_middle", "left_rear", "right_front", "right_middle", "right_rear"]


@dataclass
class Sinusoid:
    """z = amplitude * sin(2 pi x / wavelength), sampled on [x_min, x_max]."""

    amplitude: float = 0.02
    wavelength: float = 1.0
    x_min: float = -2.0
    x_max: float = 5.0
    half_width_y: float = 1.0
    dx: float = 0.01
    rows: int = 11

    def height(self, x: float) -> float:
        return self.amplitude * math.sin(2.0 * math.pi * x / self.wavelength)


def load(path: Path = MER_TOML) -> dict:
    with open(path, "rb") as f:
        return tomllib.load(f)


def level_side(g: dict) -> dict:
    """Level pose of one side in its plane ([x, z] relative to the pivots), as
    crates/rover/src/kin.rs::level_side (seed 000 kinematics)."""
    sigma = 1.0 if g.get("rocker_wheel", "front") == "front" else -1.0
    sg, cg = math.sin(0.5 * g["gamma"]), math.cos(0.5 * g["gamma"])
    sb, cb = math.sin(0.5 * g["beta"]), math.cos(0.5 * g["beta"])
    return {
        "sigma": sigma,
        "rocker_wheel": (sigma * g["l1"] * sg, -g["l1"] * cg),
        "bogie_pivot": (-sigma * g["lb"] * sg, -g["lb"] * cg),
        "bogie_front": (g["l2"] * sb, -g["l2"] * cb),
        "bogie_rear": (-g["l2"] * sb, -g["l2"] * cb),
    }


def total_mass(p: dict) -> float:
    return p["chassis"]["mass"] + 2 * p["rocker"]["mass"] + 2 * p["bogie"]["mass"] + 6 * p["wheel"]["mass"]


def chassis_height_above_wheel_centres(p: dict) -> float:
    """Chassis centre of mass above the (level) wheel centres."""
    return -(p["geometry"]["pivot_z"] + level_side(p["geometry"])["rocker_wheel"][1])


def _f(*xs: float) -> str:
    return " ".join(f"{x:.9g}" for x in xs)


def mjcf(
    p: dict | None = None,
    terrain: str = "flat",
    timestep: float = 0.002,
    friction: float | None = None,
    sinusoid: Sinusoid | None = None,
    x0: float = 0.0,
) -> str:
    """The MJCF text (see the module docs). ``friction`` defaults to
    mer.toml's contact.friction; the chassis centre of mass starts at
    x = ``x0``, wheels 1 mm above the ground under the level pose."""
    p = p or load()
    g = p["geometry"]
    mu = p["contact"]["friction"] if friction is None else friction
    r, half_b = g["wheel_radius"], 0.5 * g["wheel_width"]
    ls = level_side(g)
    sin = sinusoid or Sinusoid()
    ground_z = 0.0 if terrain == "flat" else max(sin.height(x0 + dx) for dx in (-0.75, 0.0, 0.75))
    z0 = ground_z + r + chassis_height_above_wheel_centres(p) + 0.001
    damp = p["damping"]
    m = p["motor"]
    tau = m["torque_limit"]

    def inertial(mass: float, diag, pos=(0.0, 0.0, 0.0)) -> str:
        return f'<inertial pos="{_f(*pos)}" mass="{mass:.9g}" diaginertia="{_f(*diag)}"/>'

    def wheel(name: str, pos) -> str:
        w = p["wheel"]
        return (
            f'<body name="wheel_{name}" pos="{_f(pos[0], 0.0, pos[1])}">'
            f'{inertial(w["mass"], (w["transverse_inertia"], w["spin_inertia"], w["transverse_inertia"]))}'
            f'<joint name="spin_{name}" type="hinge" axis="0 1 0" damping="{damp["wheel"]:.9g}" '
            f'actuatorfrclimited="true" actuatorfrcrange="{-tau:.9g} {tau:.9g}"/>'
            f'<geom name="tyre_{name}" type="cylinder" size="{r:.9g} {half_b:.9g}" zaxis="0 1 0" '
            f'contype="1" conaffinity="0" condim="3" friction="{mu:.9g} 0 0" rgba="0.2 0.2 0.2 1"/>'
            "</body>"
        )

    sides = []
    for side, s in (("left", 1.0), ("right", -1.0)):
        rk, bg = p["rocker"], p["bogie"]
        front, middle, rear = (f"{side}_{k}" for k in ("front", "middle", "rear"))
        rocker_wheel, bogie_fore, bogie_aft = (front, middle, rear) if ls["sigma"] > 0 else (rear, front, middle)
        bp = ls["bogie_pivot"]
        sides.append(
            f'<body name="rocker_{side}" pos="{_f(g["pivot_x"], s * 0.5 * g["track_width"], g["pivot_z"])}">'
            f'{inertial(rk["mass"], rk["inertia"], (rk["com"][0], 0.0, rk["com"][1]))}'
            f'<joint name="rocker_{side}" type="hinge" axis="0 1 0" damping="{0.5 * damp["differential"]:.9g}"/>'
            f'<geom type="capsule" fromto="0 0 0 {_f(ls["rocker_wheel"][0], 0.0, ls["rocker_wheel"][1])}" size="0.02" contype="0" conaffinity="0"/>'
            f'<geom type="capsule" fromto="0 0 0 {_f(bp[0], 0.0, bp[1])}" size="0.02" contype="0" conaffinity="0"/>'
            f'{wheel(rocker_wheel, ls["rocker_wheel"])}'
            f'<body name="bogie_{side}" pos="{_f(bp[0], 0.0, bp[1])}">'
            f'{inertial(bg["mass"], bg["inertia"], (bg["com"][0], 0.0, bg["com"][1]))}'
            f'<joint name="bogie_{side}" type="hinge" axis="0 1 0" damping="{damp["bogie"]:.9g}"/>'
            f'<geom type="capsule" fromto="{_f(ls["bogie_front"][0], 0.0, ls["bogie_front"][1])} '
            f'{_f(ls["bogie_rear"][0], 0.0, ls["bogie_rear"][1])}" size="0.02" contype="0" conaffinity="0"/>'
            f'{wheel(bogie_fore, ls["bogie_front"])}{wheel(bogie_aft, ls["bogie_rear"])}'
            "</body></body>"
        )

    if terrain == "flat":
        asset = ""
        ground = f'<geom name="ground" type="plane" size="50 50 0.1" contype="0" conaffinity="1" friction="{mu:.9g} 0 0"/>'
    elif terrain == "sinusoid":
        ncol = int(round((sin.x_max - sin.x_min) / sin.dx)) + 1
        xs = [sin.x_min + k * sin.dx for k in range(ncol)]
        a = sin.amplitude
        # normalised to [0, 1]: z = -A + 2A * e (the grid holds both extrema)
        row = [0.5 * (1.0 + math.sin(2.0 * math.pi * x / sin.wavelength)) for x in xs]
        elevation = " ".join(f"{e:.6f}" for e in row * sin.rows)
        asset = (
            f'<asset><hfield name="sinusoid" nrow="{sin.rows}" ncol="{ncol}" '
            f'size="{_f(0.5 * (sin.x_max - sin.x_min), sin.half_width_y, 2.0 * a, 0.1)}" '
            f'elevation="{elevation}"/></asset>'
        )
        ground = (
            f'<geom name="ground" type="hfield" hfield="sinusoid" '
            f'pos="{_f(0.5 * (sin.x_min + sin.x_max), 0.0, -a)}" contype="0" conaffinity="1" friction="{mu:.9g} 0 0"/>'
        )
    else:
        raise ValueError(f"terrain = {terrain!r}: allowed flat, sinusoid")

    c = p["chassis"]
    actuators = "".join(
        f'<velocity name="kv_{w}" joint="spin_{w}" kv="{m["kp"]:.9g}"/>'
        f'<intvelocity name="ki_{w}" joint="spin_{w}" kp="{m["ki"]:.9g}" actrange="-1e6 1e6"/>'
        for w in WHEELS
    )
    return (
        f'<mujoco model="rover_{p.get("name", "mer")}">'
        '<compiler angle="radian" inertiafromgeom="false"/>'
        f'<option timestep="{timestep:.9g}" gravity="0 0 {-p["gravity"]:.9g}" integrator="implicitfast"/>'
        f"{asset}"
        f"<worldbody>{ground}"
        f'<body name="chassis" pos="{_f(x0, 0.0, z0)}"><freejoint name="chassis"/>'
        f'{inertial(c["mass"], c["inertia"])}'
        '<geom type="box" size="0.5 0.4 0.2" contype="0" conaffinity="0" rgba="0.8 0.7 0.5 1"/>'
        f'{"".join(sides)}</body></worldbody>'
        '<equality><joint name="differential" joint1="rocker_right" joint2="rocker_left" polycoef="0 -1 0 0 0"/></equality>'
        f"<actuator>{actuators}</actuator>"
        "</mujoco>"
    )


class Rover:
    """A compiled MJCF rover with the handles the benchmark needs."""

    def __init__(self, terrain: str = "flat", timestep: float = 0.002, **kw):
        import mujoco
        import numpy as np

        self.mujoco = mujoco
        self.xml = mjcf(terrain=terrain, timestep=timestep, **kw)
        self.model = mujoco.MjModel.from_xml_string(self.xml)
        self.data = mujoco.MjData(self.model)
        m = self.model
        self.spin_qpos = np.array([m.jnt_qposadr[m.joint(f"spin_{w}").id] for w in WHEELS])
        self.ki_act = np.array([m.actuator_actadr[m.actuator(f"ki_{w}").id] for w in WHEELS])
        self.chassis_qpos = m.jnt_qposadr[m.joint("chassis").id]

    def settle(self, seconds: float = 1.0) -> None:
        """Rest on the ground with zero wheel-speed command (the PI holds the
        wheels), then zero the PI integrators' error: start at rest."""
        d = self.data
        d.ctrl[:] = 0.0
        self.mujoco.mj_step(self.model, d, nstep=max(1, int(round(seconds / self.model.opt.timestep))))
        d.act[self.ki_act] = d.qpos[self.spin_qpos]
        d.qvel[:] = 0.0
        d.time = 0.0

    def command(self, wheel_speed: float) -> None:
        self.data.ctrl[:] = wheel_speed

    def chassis_x(self) -> float:
        return float(self.data.qpos[self.chassis_qpos])

    def chassis_xyz(self):
        return self.data.qpos[self.chassis_qpos : self.chassis_qpos + 3]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--terrain", default="flat", choices=["flat", "sinusoid"])
    ap.add_argument("--timestep", type=float, default=0.002)
    ap.add_argument("-o", "--output", default="-")
    args = ap.parse_args()
    xml = mjcf(terrain=args.terrain, timestep=args.timestep)
    if args.output == "-":
        print(xml)
    else:
        Path(args.output).write_text(xml)


if __name__ == "__main__":
    main()
