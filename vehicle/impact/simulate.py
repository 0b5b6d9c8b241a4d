"""Run one vehicle-into-hardware impact in pybullet and record it.

`simulate_impact(setup)` builds a fresh DIRECT world, places the vehicle, builds the hardware,
steps at `dt_s` for `duration_s`, and returns an `ImpactResult`: the vehicle CG's motion on the
simulation grid, the energy ledger and the hardware's response. `to_channels()` and `to_path()`
turn it into the contracts every later stage takes (`VehicleChannels`, `VehiclePath`).

Energy ledger (J), all measured independently during the run:
  vehicle_mechanical_lost  kinetic + gravitational + suspension-spring energy lost by the vehicle
  crush                    work of the front crush motor (force x crush rate)
  side_crush               work of the two front-corner side crush motors
  suspension_damping       c v^2 of the four dampers
  rolling_resistance       rolling-resistance torque x wheel spin
  contact_friction         |F_t . v_slip| at every vehicle contact (tyres, body on hardware)
  contact_impulse          inelastic normal impulses at vehicle contacts (bodies struck), see
                           vehicle/impact/contact_energy.py
  hardware_on_ground       friction and impulses of hardware bodies on the ground
  hardware_on_hardware     the same between hardware bodies (moving ones only) and between the
                           links of a self-colliding hardware body (the guardrail's posts)
  hardware_<element>       what each hardware element dissipated
  hardware_stored          hardware kinetic + potential + elastic energy at the end
  residual                 lost minus everything absorbed or stored: contact-impulse losses and
                           integration error; the energy test requires it below 5 % of lost.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from math import isfinite, sqrt

import numpy as np

from plumbing.constants import G0
from plumbing.errors import SimulationError
from plumbing.progress import Progress, ProgressThrottle
from vehicle.channels import Accelerometer, VehicleChannels
from vehicle.impact._pybullet import pb
from vehicle.impact.contact_energy import Snapshot, contact_dissipation, snapshot
from vehicle.impact.hardware.base import Hardware
from vehicle.impact.scene import SceneRecorder, SceneRecording
from vehicle.impact.vehicle_body import VehicleBody
from vehicle.impact.world import make_world, quat_xyzw_to_wxyz
from vehicle.vehicle_spec import VehicleSpec

CHANNEL_RATE_HZ = 10_000.0
HISTORY_EVERY_S = 1e-3  # sampling of the hardware response's time histories


@dataclass
class ImpactSetup:
    vehicle: VehicleSpec
    speed_mps: float
    heading_rad: float = 0.0
    position_m: tuple[float, float] = (0.0, 0.0)  # CG over the ground at t = 0
    hardware: list[Hardware] = field(default_factory=list)
    duration_s: float = 0.5
    dt_s: float = 1e-4
    ground_friction: float = 1.0  # pybullet multiplies the pair: 1.0 leaves the tyre's own value
    label: str = "impact"
    scene_every_s: float | None = 1e-3  # pose sampling for the recording; None: no scene


@dataclass
class ImpactResult:
    setup: ImpactSetup
    time_s: np.ndarray  # simulation grid, 0 = first contact with hardware (or start)
    position_m: np.ndarray  # (n, 3) CG, inertial
    quat_wxyz: np.ndarray  # (n, 4) vehicle -> inertial
    velocity_mps: np.ndarray  # (n, 3) CG, inertial
    omega_world_radps: np.ndarray  # (n, 3)
    crush_m: np.ndarray  # (n,)
    energy_j: dict[str, float]
    hardware_response: dict[str, dict]
    impact_time_s: float | None  # simulation time of first hardware contact
    contact_end_s: float | None  # last time in contact with hardware (relative time)
    # the vehicle's own figures: with steering, the largest steer angle of each front wheel (deg)
    vehicle_response: dict = field(default_factory=dict)
    scene: SceneRecording | None = None  # shapes and their poses, same time origin as time_s
    # per hardware with a `history_sample()`: {"time_s": (m,), quantity: (m,)} every
    # HISTORY_EVERY_S, same time origin as time_s (rail deflection, post rotation, stroke, ...)
    hardware_history: dict[str, dict[str, np.ndarray]] = field(default_factory=dict)

    @property
    def rotation(self) -> np.ndarray:
        """(n, 3, 3) vehicle -> inertial."""
        w, x, y, z = self.quat_wxyz.T
        return np.stack([
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
            np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
            np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
        ], axis=1)

    def accel_world_mps2(self) -> np.ndarray:
        return np.gradient(self.velocity_mps, self.time_s, axis=0)

    def specific_force_body_mps2(self) -> np.ndarray:
        """What a CG accelerometer fixed to the body reads: R^T (a + g0 z)."""
        f_world = self.accel_world_mps2() + np.array([0.0, 0.0, G0])
        return np.einsum("nji,nj->ni", self.rotation, f_world)

    def omega_body_radps(self) -> np.ndarray:
        return np.einsum("nji,nj->ni", self.rotation, self.omega_world_radps)

    def euler_rpy_deg(self) -> np.ndarray:
        """(n, 3) roll, pitch, yaw (deg) of the ZYX sequence, for output only."""
        R = self.rotation
        roll = np.arctan2(R[:, 2, 1], R[:, 2, 2])
        pitch = -np.arcsin(np.clip(R[:, 2, 0], -1, 1))
        yaw = np.unwrap(np.arctan2(R[:, 1, 0], R[:, 0, 0]))
        return np.degrees(np.stack([roll, pitch, yaw], axis=1))

    def to_channels(self) -> VehicleChannels:
        """CG accelerometer and rate gyros at 10 kHz (vehicle frame, DESIGN convention)."""
        t_out = _channel_grid(self.time_s)
        f = _resample(self.time_s, self.specific_force_body_mps2(), t_out)
        w = _resample(self.time_s, self.omega_body_radps(), t_out)
        return VehicleChannels(
            time_s=t_out,
            accelerometers=(Accelerometer("cg", np.zeros(3), f),),
            angular_rate_radps=w,
            rate_axes=(True, True, True),
            impact_speed_mps=self.setup.speed_mps,
            cfc={"cg": None, "angular_rate": None},
            metadata={"source": f"pybullet:{self.setup.label}", "source_convention": "DESIGN (x fwd, y left, z up)",
                      "test_id": self.setup.label, "vehicle": self.setup.vehicle.name, "simulated": True},
        )

    def to_path(self):
        """The simulated path, stations at the simulation grid: positions, attitudes and CG
        velocities exactly as pybullet integrated them. Body rates are derived from the attitudes
        (VehiclePath's stencils) rather than taken from pybullet: its semi-implicit step turns the
        attitude by the end-of-step rate, so the end-of-step rates do not integrate to the
        attitude increments where contact impulses change them within a step."""
        from vehicle.path import VehiclePath

        return VehiclePath.from_arrays(self.time_s, self.position_m, self.quat_wxyz,
                                       velocity_mps=self.velocity_mps,
                                       metadata={"source": f"pybullet:{self.setup.label}"})


def _channel_grid(t: np.ndarray) -> np.ndarray:
    dt = 1.0 / CHANNEL_RATE_HZ
    n = int(np.floor((t[-1] - t[0]) / dt + 1e-9)) + 1
    return t[0] + dt * np.arange(n)


def _resample(t: np.ndarray, y: np.ndarray, t_out: np.ndarray) -> np.ndarray:
    if t.size == t_out.size and np.allclose(t, t_out, atol=1e-12):
        return y.copy()
    return np.stack([np.interp(t_out, t, y[:, k]) for k in range(y.shape[1])], axis=1)


def _free_base_cached(client: int, body: int, cache: dict) -> bool:
    if body not in cache:
        cache[body] = pb.getDynamicsInfo(body, -1, physicsClientId=client)[0] > 0.0
    return cache[body]


def _at_rest(frame, tol_mps: float = 1e-3) -> bool:
    """True when a snapshot frame (position, velocity, angular velocity) shows no motion."""
    if frame is None:
        return False
    _, v, w = frame
    return max(abs(v[0]), abs(v[1]), abs(v[2]), abs(w[0]), abs(w[1]), abs(w[2])) < tol_mps


def simulate_impact(setup: ImpactSetup, progress: Progress | None = None) -> ImpactResult:
    """Run the impact; `progress(done_s, total_s)` (optional) is called with the simulated time
    every plumbing.progress.PROGRESS_EVERY_S of wall time at most, and once at the end with
    done_s == total_s."""
    world = make_world(setup.dt_s, ground_friction=setup.ground_friction)
    throttle = ProgressThrottle(progress, setup.duration_s)
    try:
        result = _run(world, setup, throttle)
    finally:
        world.close()
    throttle.finish()
    return result


def _run(world, setup: ImpactSetup, throttle: ProgressThrottle) -> ImpactResult:
    c = world.client
    veh = VehicleBody(world, setup.vehicle, setup.position_m, setup.heading_rad, setup.speed_mps)
    world.vehicle_id = veh.id
    world.vehicle_links = veh.links
    world.vehicle_box = (veh.layout.body_box_center_m - veh.layout.sprung_com_m, veh.layout.body_box_half_m)
    world.vehicle_roof = setup.vehicle.roof
    for hw in setup.hardware:
        hw.build(world)
    recorder = None
    if setup.scene_every_s:
        # Height fields are drawn from the hardware's own grid: pybullet's getCollisionShapeData
        # prints to stdout on them (it would corrupt `--json` output).
        fields = {hw.name: grid for hw in setup.hardware if (grid := hw.scene_height_field()) is not None}
        owners = {"vehicle": [veh.id], **{hw.name: hw.body_ids() for hw in setup.hardware if hw.name not in fields}}
        recorder = SceneRecorder(c, owners, int(round(setup.scene_every_s / setup.dt_s)), fields)
    e0 = veh.mechanical_energy()
    hw0 = sum(hw.stored_energy_j() for hw in setup.hardware)

    n = int(round(setup.duration_s / setup.dt_s)) + 1
    pos = np.empty((n, 3))
    quat = np.empty((n, 4))
    vel = np.empty((n, 3))
    omega = np.empty((n, 3))
    crush = np.empty(n)
    friction_j = impulse_j = 0.0
    hw_ground_j = 0.0
    hw_among_j = 0.0
    before = Snapshot()  # nothing stored before the first step
    free_base: dict = {}
    impact_step = None
    last_contact_step = None
    v_limit = 2.0 * setup.speed_mps + 20.0
    history_every = max(1, int(round(HISTORY_EVERY_S / setup.dt_s)))
    sampled = [hw for hw in setup.hardware if hasattr(hw, "history_sample")]
    history_steps: list[int] = []
    history_rows: dict[str, list[dict[str, float]]] = {hw.name: [] for hw in sampled}
    throttle.start()  # the first report waits one period of stepping, not of building

    readout = world.readout
    ground = {world.ground_id}
    clears_readout = [getattr(hw, "changes_state_in_step", True) for hw in setup.hardware]
    live = [b for hw in setup.hardware for b in hw.body_ids()]
    self_colliding = [b for hw in setup.hardware for b in getattr(hw, "self_colliding_bodies", ())]
    live_key = None
    for i in range(n):
        if i < n - 1:
            throttle.tick(i * setup.dt_s)
        p, q, v, w = veh.cg_state()
        v0, v1, v2 = v.tolist()
        # finite, and slower than v_limit (the square root of the plain sum: a check, no figure)
        if not (isfinite(sum(p.tolist())) and sqrt(v0 * v0 + v1 * v1 + v2 * v2) < v_limit):
            raise SimulationError(f"{setup.label}: vehicle state diverged at t = {i * setup.dt_s:.4f} s "
                                  f"(speed {np.linalg.norm(v):.3g} m/s, position {p.round(2).tolist()})")
        pos[i], quat[i], vel[i], omega[i] = p, q, v, w  # quat: x y z w here, w x y z after the loop
        crush[i] = veh.state.crush_m
        if live_key != (key := tuple(live)):  # the hardware's bodies (before_step may remove some)
            live_key = key
            hw_bodies = set(live)
            impact_bodies = {b for hw in setup.hardware if getattr(hw, "marks_impact", True) for b in hw.body_ids()}
            recorded = {veh.id, *hw_bodies}
            for b in live:
                _free_base_cached(c, b, free_base)
        if recorder is not None:
            recorder.capture(i, i * setup.dt_s, recorded, readout)
        if i == n - 1:
            break
        contacts = world.solved(veh.contacts())
        if any(cp[2] in impact_bodies for cp in contacts):
            if impact_step is None:
                impact_step = i
            last_contact_step = i
        f_j, i_j = contact_dissipation(readout, contacts, before, ground, setup.dt_s)
        friction_j += f_j
        impulse_j += i_j
        # One query for every contact in the world tells which bodies have any: the per-body
        # queries below return nothing for the others (most posts of a long rail).
        in_contact = {b for cp in pb.getContactPoints(physicsClientId=c) for b in (cp[1], cp[2])}
        for b in hw_bodies:
            if b not in in_contact or _at_rest(before.get((b, -1))):
                continue  # a resting body's ground contact takes no energy (most barrel rows)
            on_ground = pb.getContactPoints(bodyA=b, bodyB=world.ground_id, physicsClientId=c)
            if on_ground:
                hw_ground_j += sum(contact_dissipation(readout, on_ground, before, ground, setup.dt_s))
            # Hardware striking hardware (a pushed barrel row into the next): each pair once.
            among = [cp for cp in pb.getContactPoints(bodyA=b, physicsClientId=c)
                     if cp[2] in hw_bodies and (cp[2] > b or _at_rest(before.get((cp[2], -1))))]
            if among:
                hw_among_j += sum(contact_dissipation(readout, among, before, ground, setup.dt_s))
        # Links of one body striking each other (posts of one multibody), whatever its base does.
        for b in self_colliding:
            if b in in_contact and (own := pb.getContactPoints(bodyA=b, bodyB=b, physicsClientId=c)):
                hw_among_j += sum(contact_dissipation(readout, own, before, ground, setup.dt_s))
        veh.apply_controls(contacts)
        for hw, clears in zip(setup.hardware, clears_readout, strict=True):
            hw.before_step(world, i * setup.dt_s)
            if clears:
                readout.clear()
        if sampled and i % history_every == 0:
            history_steps.append(i)
            for hw in sampled:
                history_rows[hw.name].append(hw.history_sample())
        if any(hw.run_complete for hw in setup.hardware):
            n = i + 1  # a hardware ended the run here (vehicle left a terrain field): state i is the last
            break
        # Velocities before the step, for the impulse work at the contacts it will solve: the
        # vehicle, what it touches now, and free hardware bodies (they may be struck next). A
        # fixed-base body (rail, post) first touched in the next step falls back to its
        # after-step velocity, which it shares with the vehicle there (inelastic contact).
        touching = {cp[2] for cp in contacts}
        live = [b for hw in setup.hardware for b in hw.body_ids()]  # before_step may remove bodies
        candidates = [b for b in live if b in touching
                      or (free_base[b] if b in free_base else _free_base_cached(c, b, free_base))]
        before = snapshot(readout, [veh.id, *candidates], free_base)
        world.step()

    pos, quat, vel, omega, crush = pos[:n], quat_xyzw_to_wxyz(quat[:n]), vel[:n], omega[:n], crush[:n]
    e1 = veh.mechanical_energy()
    lost = sum(e0.values()) - sum(e1.values())
    energy = {
        "vehicle_kinetic_initial": e0["kinetic_j"],
        "vehicle_kinetic_final": e1["kinetic_j"],
        "vehicle_mechanical_lost": lost,
        "crush": veh.state.crush_energy_j,
        "side_crush": veh.state.side_crush_energy_j,
        "suspension_damping": veh.state.damper_energy_j,
        "rolling_resistance": veh.state.rolling_energy_j,
        "contact_friction": friction_j,
        "contact_impulse": impulse_j,
        "hardware_on_ground": hw_ground_j,
        "hardware_on_hardware": hw_among_j,
    }
    for hw in setup.hardware:
        for name, value in hw.absorbed_energy_j().items():
            energy[f"hardware_{hw.name}_{name}"] = value
    energy["hardware_stored"] = sum(hw.stored_energy_j() for hw in setup.hardware) - hw0
    accounted = sum(v for k, v in energy.items() if k not in
                    ("vehicle_kinetic_initial", "vehicle_kinetic_final", "vehicle_mechanical_lost"))
    energy["residual"] = lost - accounted

    t_sim = setup.dt_s * np.arange(n)
    t0 = t_sim[impact_step] if impact_step is not None else 0.0
    return ImpactResult(
        setup=setup, time_s=t_sim - t0, position_m=pos, quat_wxyz=quat, velocity_mps=vel,
        omega_world_radps=omega, crush_m=crush, energy_j=energy,
        hardware_response={hw.name: hw.response() for hw in setup.hardware},
        vehicle_response={} if veh.steering is None else
        {"max_abs_steer_by_front_wheel_deg": np.degrees(veh.state.max_abs_steer_rad).tolist(),
         "steer_least_by_front_wheel_deg": np.degrees(veh.state.steer_range_rad[0]).tolist(),
         "steer_greatest_by_front_wheel_deg": np.degrees(veh.state.steer_range_rad[1]).tolist()},
        impact_time_s=None if impact_step is None else float(t0),
        contact_end_s=None if last_contact_step is None else float(t_sim[last_contact_step] - t0),
        scene=None if recorder is None else recorder.result(float(t0)),
        hardware_history=_histories(t_sim[history_steps] - t0 if history_steps else np.zeros(0), history_rows),
    )


def _histories(time_s: np.ndarray, rows: dict[str, list[dict[str, float]]]) -> dict[str, dict[str, np.ndarray]]:
    """Each hardware's sampled rows as arrays, with the shared time axis."""
    out = {}
    for name, samples in rows.items():
        if samples:
            out[name] = {"time_s": np.asarray(time_s, float),
                         **{key: np.array([row[key] for row in samples], float) for key in samples[0]}}
    return out
