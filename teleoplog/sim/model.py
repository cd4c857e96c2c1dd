"""The MuJoCo model of the iCub: built from the icub-models URDF, compiled once, cached.

What is added to the URDF (see docs/simulation.md for the reasons):

- mesh paths made absolute (``package://iCub/`` -> the icub-models share directory),
  visual meshes kept (MuJoCo discards them by default for a URDF), static frames fused
  into their moving parent except the sites we add (soles, head);
- a free joint on ``root_link`` (floating base) and a floor plane whose top is at the
  bottom of the feet's collision boxes, placed so that the URDF's sole frames are at
  z = 0 in the home posture (the project's world frame: origin on the ground midway
  between the soles, x forward, y left, z up);
- a PID position servo (MuJoCo's ``pid`` actuator, position input only) on each of the
  32 controlled joints, with gains after the iCub's Gazebo control boards, rotor
  armature, the URDF's effort limits where they are physical (legs);
- contacts: the robot's collision geoms touch the floor only (no self collision); the
  feet are the URDF's thin sole boxes, friction 1 (Gazebo's mu), condim 3, a stiff
  contact (solref 5 ms);
- a head camera (on the ``head`` link, looking forward) and a fixed third-person camera;
  the meshes are decimated on a 6 mm grid (teleoplog.sim.meshes) so that software
  rendering stays fast.
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from teleoplog.control.robot import urdf_effort_limits
from teleoplog.errors import ConfigError, ModelError
from teleoplog.files.atomic import write_bytes_atomically, write_text_atomically
from teleoplog.sim._mujoco import mujoco
from teleoplog.sim.joints import CONTROLLED_JOINTS
from teleoplog.sim.meshes import cluster_decimate, read_binary_stl

DEFAULT_MODEL_NAME = "iCubGazeboV2_7"
FLOATING_BASE_JOINT = "floating_base"
SOLE_SITES = {"left": "l_sole", "right": "r_sole"}
FOOT_CONTACT_GEOMS = {"left": "l_foot_contact", "right": "r_foot_contact"}
HEAD_CAMERA = "head"
THIRD_PERSON_CAMERA = "third_person"
CAMERA_NAMES: tuple[str, ...] = (HEAD_CAMERA, THIRD_PERSON_CAMERA)
FLOOR_GEOM = "floor"
MAX_CAMERA_SIZE = (640, 480)
"""The offscreen framebuffer (width, height): the largest camera image that can be rendered."""

_ROBOT_CONTACT_BIT = 2
"""Robot collision geoms have contype 2 and conaffinity 0: they touch the floor, not
each other (the floor has contype 0, conaffinity 2)."""
_COLLISION_GROUP = 3
"""Collision geoms go to geom group 3, which MuJoCo does not render by default."""


@dataclass(frozen=True)
class JointServo:
    """The low-level position controller of one joint and its drive.

    Force: ``kp (q_cmd - q) - kv qdot + ki * integral(q_cmd - q)``, clamped to
    ``effort_limit`` (None: unlimited), on a joint with rotor inertia ``armature``.
    """

    kp: float
    kv: float
    ki: float = 0.0
    integral_limit: float = 0.0
    armature: float = 0.05

    def __post_init__(self) -> None:
        for name in ("kp", "kv", "ki", "integral_limit", "armature"):
            value = getattr(self, name)
            if not np.isfinite(value) or value < 0:
                raise ConfigError(f"servo {name} must be a finite non-negative number, got {value}")
        if self.kp <= 0:
            raise ConfigError(f"servo kp must be positive, got {self.kp}")


LEG_SERVO = JointServo(kp=1000.0, kv=10.0, ki=100.0, integral_limit=0.05, armature=0.05)
"""Legs: Gazebo's kp 1000 N m/rad, kd 10 N m s/rad; a faster integral (the real boards
run a PID) removes the gravity sag within a fraction of a second."""
TORSO_SERVO = JointServo(kp=1000.0, kv=10.0, ki=100.0, integral_limit=0.05, armature=0.05)
ARM_SERVO = JointServo(kp=300.0, kv=5.0, ki=30.0, integral_limit=0.05, armature=0.02)
WRIST_SERVO = JointServo(kp=50.0, kv=1.0, ki=5.0, integral_limit=0.05, armature=0.005)
NECK_SERVO = JointServo(kp=100.0, kv=2.0, ki=10.0, integral_limit=0.05, armature=0.01)


def default_servo(joint: str) -> JointServo:
    """The default servo of a controlled joint, by body part."""
    if joint.startswith("torso"):
        return TORSO_SERVO
    if joint.startswith("neck"):
        return NECK_SERVO
    if "wrist" in joint:
        return WRIST_SERVO
    if "shoulder" in joint or "elbow" in joint:
        return ARM_SERVO
    return LEG_SERVO


@dataclass(frozen=True)
class ModelConfig:
    """Everything that changes the compiled MuJoCo model (it is the cache key).

    ``servo_overrides`` maps joint names to a :class:`JointServo` replacing the default.
    """

    model_name: str = DEFAULT_MODEL_NAME
    timestep: float = 0.002
    foot_friction: float = 1.0
    foot_condim: int = 3
    contact_timeconst: float = 0.005
    servo_overrides: tuple[tuple[str, JointServo], ...] = ()
    visual_mesh_cell_m: float = 0.006
    render_samples: int = 0
    head_camera_fovy_deg: float = 60.0
    third_person_eye: tuple[float, float, float] = (1.6, -1.1, 1.0)
    third_person_target: tuple[float, float, float] = (0.0, 0.0, 0.45)
    third_person_fovy_deg: float = 45.0

    def __post_init__(self) -> None:
        if not (0 < self.timestep <= 0.01):
            raise ConfigError(f"physics timestep must be in (0, 0.01] s, got {self.timestep}")
        if self.foot_friction <= 0:
            raise ConfigError(f"foot friction must be positive, got {self.foot_friction}")
        if self.foot_condim not in (1, 3, 4, 6):
            raise ConfigError(f"foot condim must be 1, 3, 4 or 6, got {self.foot_condim}")
        if self.contact_timeconst < 2 * self.timestep:
            raise ConfigError(
                f"contact time constant ({self.contact_timeconst} s) must be at least twice "
                f"the physics timestep ({self.timestep} s)"
            )
        if not (np.isfinite(self.visual_mesh_cell_m) and 0 <= self.visual_mesh_cell_m <= 0.05):
            raise ConfigError(
                "visual mesh cell must be in [0, 0.05] m (0: full meshes), "
                f"got {self.visual_mesh_cell_m}"
            )
        if self.render_samples not in (0, 1, 2, 4, 8):
            raise ConfigError(f"render samples must be 0, 1, 2, 4 or 8, got {self.render_samples}")
        unknown = [name for name, _ in self.servo_overrides if name not in CONTROLLED_JOINTS]
        if unknown:
            raise ConfigError(f"servo overrides name unknown joints: {', '.join(unknown)}")

    @classmethod
    def with_servos(cls, servos: Mapping[str, JointServo], **fields) -> ModelConfig:
        """A config whose servo overrides come from a mapping (kept sorted, hashable)."""
        return cls(servo_overrides=tuple(sorted(servos.items())), **fields)

    def servo(self, joint: str) -> JointServo:
        """The servo of ``joint`` under this configuration."""
        return dict(self.servo_overrides).get(joint, default_servo(joint))


@dataclass(frozen=True)
class RobotModel:
    """A compiled model and the name-resolved addresses the simulator needs.

    Arrays are indexed in the order of :data:`CONTROLLED_JOINTS`. ``model`` is shared by
    every simulator built from the same configuration: treat it as read-only.
    """

    model: mujoco.MjModel
    config: ModelConfig
    joint_qpos: np.ndarray
    joint_dof: np.ndarray
    actuator: np.ndarray
    actuator_act: np.ndarray
    base_qpos: int
    base_dof: int
    root_body: int
    sole_site: dict[str, int]
    foot_geom: dict[str, int]
    floor_geom: int
    floor_height: float
    camera: dict[str, int] = field(default_factory=dict)

    @property
    def joint_ranges(self) -> np.ndarray:
        """Joint limits (32 x 2, rad) from the URDF."""
        model = self.model
        ids = [model.joint(name).id for name in CONTROLLED_JOINTS]
        return model.jnt_range[ids].copy()


def urdf_path(model_name: str = DEFAULT_MODEL_NAME) -> Path:
    """The URDF file of an icub-models robot; ModelError if it is not installed."""
    try:
        import icub_models
    except ImportError as error:  # pragma: no cover - a declared dependency
        raise ModelError("the icub-models package is not installed") from error
    try:
        path = Path(icub_models.get_model_file(model_name))
    except Exception as error:  # icub_models raises its own errors for unknown names
        raise ModelError(f"icub-models has no robot named {model_name!r}") from error
    if not path.is_file():
        raise ModelError(f"icub-models robot {model_name!r}: URDF not found at {path}")
    return path


def mesh_root() -> Path:
    """The directory that ``package://iCub/`` stands for (it holds ``meshes/``)."""
    import icub_models

    return Path(icub_models.get_models_path()).parent


def mujoco_urdf_text(model_name: str = DEFAULT_MODEL_NAME) -> str:
    """The URDF text with absolute mesh paths and MuJoCo compiler options injected."""
    text = urdf_path(model_name).read_text()
    root = mesh_root()
    if not (root / "meshes").is_dir():
        raise ModelError(f"icub-models meshes not found under {root}")
    text = text.replace("package://iCub/", f"{root.as_posix()}/")
    options = (
        '<mujoco><compiler discardvisual="false" fusestatic="false" strippath="false" '
        'balanceinertia="true"/></mujoco>'
    )
    text, count = re.subn(r"(<robot\b[^>]*>)", lambda m: m.group(1) + options, text, count=1)
    if count != 1:
        raise ModelError(f"{urdf_path(model_name)} is not a URDF (no <robot> element)")
    return text


def _look_at_quat(eye: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Quaternion (wxyz) of a MuJoCo camera at ``eye`` looking at ``target``, z up."""
    backward = eye - target
    backward /= np.linalg.norm(backward)
    right = np.cross([0.0, 0.0, 1.0], backward)
    right /= np.linalg.norm(right)
    up = np.cross(backward, right)
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, np.column_stack([right, up, backward]).ravel())
    return quat


def _add_scenery(spec: mujoco.MjSpec, config: ModelConfig, floor_height: float) -> None:
    """Floor, sky, lights and the fixed third-person camera."""
    spec.add_texture(
        name="sky", type=mujoco.mjtTexture.mjTEXTURE_SKYBOX,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT,
        rgb1=[0.55, 0.7, 0.9], rgb2=[0.1, 0.12, 0.2], width=64, height=64,
    )
    spec.add_texture(
        name="checker", type=mujoco.mjtTexture.mjTEXTURE_2D,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
        rgb1=[0.25, 0.3, 0.35], rgb2=[0.75, 0.75, 0.7], width=256, height=256,
    )
    material = spec.add_material(name="floor", texrepeat=[2, 2], texuniform=True,
                                 reflectance=0.0)
    material.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "checker"
    spec.worldbody.add_geom(
        name=FLOOR_GEOM, type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[20.0, 20.0, 0.5],  # 40 m square, drawn as a 0.5 m grid
        pos=[0.0, 0.0, floor_height], material="floor",
        contype=0, conaffinity=_ROBOT_CONTACT_BIT, condim=config.foot_condim,
        friction=[config.foot_friction, 0.005, 0.0001],
        solref=[config.contact_timeconst, 1.0],  # MuJoCo averages both geoms' solref
    )
    for direction, diffuse in (([-0.2, 0.3, -1.0], 0.7), ([-1.0, -0.5, -0.6], 0.35)):
        spec.worldbody.add_light(type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL, pos=[0, 0, 3],
                                 dir=direction, diffuse=[diffuse] * 3, castshadow=False)
    eye = np.array(config.third_person_eye, dtype=float)
    target = np.array(config.third_person_target, dtype=float)
    if np.linalg.norm(eye - target) < 1e-6:
        raise ConfigError("the third-person camera's eye and target coincide")
    spec.worldbody.add_camera(
        name=THIRD_PERSON_CAMERA, pos=eye.tolist(), quat=_look_at_quat(eye, target).tolist(),
        fovy=config.third_person_fovy_deg,
    )
    spec.visual.global_.offwidth = MAX_CAMERA_SIZE[0]
    spec.visual.global_.offheight = MAX_CAMERA_SIZE[1]
    spec.visual.quality.offsamples = config.render_samples


def _set_contacts(spec: mujoco.MjSpec, config: ModelConfig) -> None:
    """Collision geoms touch the floor only; the feet get the contact parameters."""
    solref = [config.contact_timeconst, 1.0]
    for geom in spec.geoms:
        if geom.contype == 0 and geom.conaffinity == 0:
            continue  # a visual geom
        geom.contype, geom.conaffinity, geom.group = _ROBOT_CONTACT_BIT, 0, _COLLISION_GROUP
        geom.solref = solref
        geom.condim = config.foot_condim
        geom.friction = [config.foot_friction, 0.005, 0.0001]
        body = geom.parent.name
        if geom.type == mujoco.mjtGeom.mjGEOM_BOX and body in ("l_foot", "r_foot"):
            geom.name = FOOT_CONTACT_GEOMS["left" if body == "l_foot" else "right"]
    for side, name in FOOT_CONTACT_GEOMS.items():
        if spec.geom(name) is None:
            raise ModelError(f"the URDF has no box collision on the {side} foot")


def _add_servos(spec: mujoco.MjSpec, config: ModelConfig) -> None:
    """A PID position servo per controlled joint (position input only)."""
    joints = {joint.name: joint for joint in spec.joints}
    missing = [name for name in CONTROLLED_JOINTS if name not in joints]
    if missing:
        raise ModelError(f"the URDF lacks controlled joints: {', '.join(missing)}")
    urdf_effort = urdf_effort_limits(config.model_name)
    for name in CONTROLLED_JOINTS:
        servo = config.servo(name)
        joints[name].armature = servo.armature
        actuator = spec.add_actuator(name=name, target=name,
                                     trntype=mujoco.mjtTrn.mjTRN_JOINT)
        actuator.set_to_pid(
            kp=servo.kp, kv=servo.kv, ki=servo.ki if servo.ki > 0 else -1,
            imax=servo.integral_limit if servo.ki > 0 and servo.integral_limit > 0 else -1,
            inheritrange=1.0, ctrlspec=int(mujoco.mjtCtrlInput.mjINPUT_POS),
        )
        effort = urdf_effort.get(name)
        if effort is not None and effort < 1000.0:  # the URDF's 50000 means "unlimited"
            actuator.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
            actuator.forcerange = [-effort, effort]


def _sole_to_floor_offset(spec: mujoco.MjSpec) -> float:
    """Height of the URDF sole frame above the bottom of its foot's collision box (m).

    In iCubGazeboV2_7 the sole frame is 10.5 mm above the box (and the foot mesh)
    bottom; the floor is lowered by this much so that the sole frames are on z = 0.
    """
    compiled = spec.copy().compile()
    data = mujoco.MjData(compiled)
    mujoco.mj_kinematics(compiled, data)
    offsets = []
    for side in ("left", "right"):
        geom = compiled.geom(FOOT_CONTACT_GEOMS[side]).id
        site = compiled.site(SOLE_SITES[side]).id
        rotation = data.site_xmat[site].reshape(3, 3)
        box_in_sole = rotation.T @ (data.geom_xpos[geom] - data.site_xpos[site])
        offsets.append(-box_in_sole[2] + compiled.geom_size[geom][2])
    return float(np.mean(offsets))


def _decimate_meshes(spec: mujoco.MjSpec, cell: float) -> None:
    """Replace each binary-STL mesh by its clustered version on a ``cell`` grid (m)."""
    for mesh in spec.meshes:
        corners = read_binary_stl(mesh.file) if mesh.file else None
        if corners is None:
            continue
        vertices, faces = cluster_decimate(corners * np.asarray(mesh.scale), cell)
        if len(vertices) < 8 or len(faces) < 8:
            continue  # too small for this grid: keep the original
        mesh.file = ""
        mesh.scale = [1.0, 1.0, 1.0]
        mesh.uservert = vertices.ravel().tolist()
        mesh.userface = faces.ravel().tolist()


def build_spec(config: ModelConfig) -> tuple[mujoco.MjSpec, float]:
    """The model specification and the floor height (z of the floor's top, m)."""
    spec = mujoco.MjSpec.from_string(mujoco_urdf_text(config.model_name))
    spec.modelname = f"teleoplog_{config.model_name}"
    if config.visual_mesh_cell_m > 0:
        _decimate_meshes(spec, config.visual_mesh_cell_m)
    for name in SOLE_SITES.values():
        spec.body(name).add_site(name=name)
    _set_contacts(spec, config)
    spec.body("root_link").add_freejoint(name=FLOATING_BASE_JOINT)
    floor_height = -_sole_to_floor_offset(spec)
    _add_servos(spec, config)
    # Head camera: head link's +z is forward, +y up (camera looks along its own -z).
    head = spec.body("head")
    head.add_camera(
        name=HEAD_CAMERA, pos=[0.0, 0.10, 0.095], xyaxes=[-1, 0, 0, 0, 1, 0],
        fovy=config.head_camera_fovy_deg,
    )
    _add_scenery(spec, config, floor_height)
    spec.option.timestep = config.timestep
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.cone = mujoco.mjtCone.mjCONE_PYRAMIDAL
    spec.compiler.fusestatic = True
    return spec, floor_height


def _compile(config: ModelConfig) -> tuple[mujoco.MjModel, float]:
    spec, floor_height = build_spec(config)
    try:
        model = spec.compile()
    except ValueError as error:
        raise ModelError(f"MuJoCo could not compile the iCub model: {error}") from error
    return model, floor_height


def _cache_key(config: ModelConfig) -> str:
    digest = hashlib.sha256()
    digest.update(mujoco.__version__.encode())
    digest.update(repr(config).encode())
    digest.update(mujoco_urdf_text(config.model_name).encode())
    digest.update(Path(__file__).read_bytes())
    return digest.hexdigest()[:20]


def default_cache_dir() -> Path:
    """``$XDG_CACHE_HOME/teleoplog/sim`` (``~/.cache/teleoplog/sim`` by default)."""
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(Path.home(), ".cache")
    return Path(base) / "teleoplog" / "sim"


def _load_or_compile(config: ModelConfig, cache_dir: Path | None) -> tuple[mujoco.MjModel, float]:
    """The compiled model, from ``cache_dir`` when a valid cached copy is there.

    The cache holds ``icub_<key>.mjb`` and ``icub_<key>.json`` (its SHA-256 and the floor
    height); a file that does not match its checksum is rebuilt, never given to MuJoCo.
    """
    if cache_dir is None:
        return _compile(config)
    path = Path(cache_dir) / f"icub_{_cache_key(config)}.mjb"
    sidecar = path.with_suffix(".json")
    if path.is_file() and sidecar.is_file():
        try:
            facts = json.loads(sidecar.read_text())
            data = path.read_bytes()
            if hashlib.sha256(data).hexdigest() == facts["sha256"]:
                return mujoco.MjModel.from_binary_path(str(path)), float(facts["floor_height"])
        except (ValueError, KeyError, OSError):
            pass  # a stale or broken cache entry: rebuild it
    model, floor_height = _compile(config)
    buffer = np.zeros(mujoco.mj_sizeModel(model), dtype=np.uint8)
    mujoco.mj_saveModel(model, None, buffer)
    data = buffer.tobytes()
    # Two processes may build the same entry at once: the second waits, then writes the
    # same bytes (a cache is never refused).
    write_bytes_atomically(path, data, wait_for_lock=True)
    facts = {"sha256": hashlib.sha256(data).hexdigest(), "floor_height": floor_height}
    write_bytes_atomically(sidecar, json.dumps(facts).encode(), wait_for_lock=True)
    return model, floor_height


def _resolve(model: mujoco.MjModel, config: ModelConfig, floor_height: float) -> RobotModel:
    joint_ids = [model.joint(name).id for name in CONTROLLED_JOINTS]
    actuators = np.array([model.actuator(name).id for name in CONTROLLED_JOINTS], dtype=np.intp)
    base = model.joint(FLOATING_BASE_JOINT).id
    return RobotModel(
        model=model,
        config=config,
        joint_qpos=model.jnt_qposadr[joint_ids].astype(np.intp),
        joint_dof=model.jnt_dofadr[joint_ids].astype(np.intp),
        actuator=actuators,
        actuator_act=model.actuator_actadr[actuators].astype(np.intp),
        base_qpos=int(model.jnt_qposadr[base]),
        base_dof=int(model.jnt_dofadr[base]),
        root_body=int(model.jnt_bodyid[base]),
        sole_site={side: model.site(name).id for side, name in SOLE_SITES.items()},
        foot_geom={side: model.geom(name).id for side, name in FOOT_CONTACT_GEOMS.items()},
        floor_geom=model.geom(FLOOR_GEOM).id,
        floor_height=floor_height,
        camera={name: model.camera(name).id for name in CAMERA_NAMES},
    )


@functools.lru_cache(maxsize=8)
def load_robot_model(
    config: ModelConfig = ModelConfig(), cache_dir: Path | None = None
) -> RobotModel:
    """The compiled iCub model for ``config``: built once per process (and, with a
    ``cache_dir``, saved there as an ``.mjb`` keyed by MuJoCo version, URDF and config)."""
    model, floor_height = _load_or_compile(config, cache_dir)
    return _resolve(model, config, floor_height)


def export_mjcf(path: Path | str, config: ModelConfig = ModelConfig()) -> Path:
    """Write the model as MJCF XML (to open it in MuJoCo's viewer); returns the path."""
    spec, _ = build_spec(config)
    spec.compile()
    path = Path(path)
    write_text_atomically(path, spec.to_xml())
    return path
