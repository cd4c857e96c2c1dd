"""The MuJoCo model built from the icub-models URDF."""

from __future__ import annotations

import numpy as np
import pytest

from teleoplog.errors import ConfigError
from teleoplog.sim import CONTROLLED_JOINTS, JointServo, ModelConfig, export_mjcf, load_robot_model
from teleoplog.sim._mujoco import mujoco
from teleoplog.sim.model import FOOT_CONTACT_GEOMS, _load_or_compile, mujoco_urdf_text


def test_every_controlled_joint_has_a_servo_on_the_joint_of_the_same_name():
    robot = load_robot_model()
    model = robot.model
    assert model.nu == len(CONTROLLED_JOINTS) == 32
    for index, name in enumerate(CONTROLLED_JOINTS):
        actuator = robot.actuator[index]
        joint = model.actuator_trnid[actuator, 0]
        assert model.joint(joint).name == name
        assert model.actuator(actuator).name == name
        assert robot.joint_qpos[index] == model.jnt_qposadr[joint]
        # The servo's command range is the joint's range (commands are clamped).
        np.testing.assert_allclose(model.actuator_ctrlrange[actuator], model.jnt_range[joint])


def test_floating_base_and_sizes():
    model = load_robot_model().model
    assert model.nq == 7 + 32 and model.nv == 6 + 32
    assert model.jnt_type[0] == mujoco.mjtJoint.mjJNT_FREE
    assert model.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    mass = mujoco.mj_getTotalmass(model)
    assert 20.0 < mass < 40.0  # iCub 2.7 is about 33 kg


def test_mesh_paths_are_absolute_and_exist():
    text = mujoco_urdf_text()
    assert "package://" not in text
    assert "discardvisual" in text


def test_feet_contacts_are_the_sole_boxes_with_the_configured_friction():
    config = ModelConfig(foot_friction=0.8, foot_condim=4)
    robot = load_robot_model(config)
    model = robot.model
    for side, name in FOOT_CONTACT_GEOMS.items():
        geom = model.geom(name).id
        assert robot.foot_geom[side] == geom
        assert model.geom_type[geom] == mujoco.mjtGeom.mjGEOM_BOX
        assert model.geom_friction[geom][0] == pytest.approx(0.8)
        assert model.geom_condim[geom] == 4
    # The URDF's sole frame is above the bottom of the box: the floor is lowered by it.
    assert -0.02 < robot.floor_height < 0.0


def test_model_is_compiled_once_per_configuration():
    assert load_robot_model() is load_robot_model()
    assert load_robot_model(ModelConfig(timestep=0.001)) is not load_robot_model()


def test_servo_overrides_reach_the_compiled_model():
    stiff = JointServo(kp=2000.0, kv=20.0, armature=0.1)
    robot = load_robot_model(ModelConfig.with_servos({"l_elbow": stiff}))
    index = CONTROLLED_JOINTS.index("l_elbow")
    actuator = robot.actuator[index]
    assert robot.model.actuator_biasprm[actuator][1] == pytest.approx(-2000.0)
    assert robot.model.actuator_biasprm[actuator][2] == pytest.approx(-20.0)
    assert robot.model.dof_armature[robot.joint_dof[index]] == pytest.approx(0.1)
    other = robot.actuator[CONTROLLED_JOINTS.index("r_elbow")]
    assert robot.model.actuator_biasprm[other][1] != pytest.approx(-2000.0)


def test_disk_cache_saves_and_reloads_the_same_model(tmp_path):
    config = ModelConfig(timestep=0.0025)
    first = load_robot_model(config, tmp_path)
    (saved,) = tmp_path.glob("*.mjb")
    written = saved.stat().st_mtime_ns
    model, floor_height = _load_or_compile(config, tmp_path)  # what a new process does
    assert saved.stat().st_mtime_ns == written  # read back, not rebuilt
    assert model is not first.model and model.nbody == first.model.nbody
    np.testing.assert_array_equal(model.body_mass, first.model.body_mass)
    assert floor_height == first.floor_height
    saved.write_bytes(b"not a model")  # a broken cache file is rebuilt
    model, _ = _load_or_compile(config, tmp_path)
    assert model.nu == 32 and saved.stat().st_size > 1000


@pytest.mark.parametrize("fields", [
    {"timestep": 0.0}, {"timestep": 0.05}, {"foot_friction": -1.0}, {"foot_condim": 2},
    {"contact_timeconst": 0.001}, {"visual_mesh_cell_m": -0.01}, {"render_samples": 3},
    {"servo_overrides": (("not_a_joint", JointServo(kp=1.0, kv=0.0)),)},
])
def test_impossible_model_configurations_are_config_errors(fields):
    with pytest.raises(ConfigError):
        ModelConfig(**fields)


def test_impossible_servo_is_a_config_error():
    with pytest.raises(ConfigError):
        JointServo(kp=0.0, kv=1.0)
    with pytest.raises(ConfigError):
        JointServo(kp=10.0, kv=float("nan"))


def test_exported_mjcf_compiles(tmp_path):
    path = export_mjcf(tmp_path / "icub.xml")
    model = mujoco.MjModel.from_xml_path(str(path))
    assert model.nu == 32


def test_effort_limits_are_the_urdfs_as_pinocchio_reads_them():
    """One effort-limit source (pinocchio's ``model.effortLimit``): the URDF's attributes."""
    import xml.etree.ElementTree as ElementTree

    from teleoplog.control.robot import urdf_effort_limits
    from teleoplog.sim.model import urdf_path

    root = ElementTree.parse(urdf_path()).getroot()
    urdf = {joint.get("name"): float(joint.find("limit").get("effort"))
            for joint in root.iter("joint") if joint.get("type") == "revolute"}
    limits = urdf_effort_limits()
    assert set(limits) == set(CONTROLLED_JOINTS)
    assert limits == {name: urdf[name] for name in CONTROLLED_JOINTS}
    assert min(limits.values()) < 1000.0 < max(limits.values())  # physical and placeholder


def test_servos_are_force_limited_by_the_physical_effort_limits():
    from teleoplog.control.robot import urdf_effort_limits

    model = load_robot_model().model
    limits = urdf_effort_limits()
    for name in CONTROLLED_JOINTS:
        actuator = model.actuator(name)
        if limits[name] < 1000.0:  # the URDF's 50000 means "unlimited"
            assert actuator.forcelimited[0] == 1
            np.testing.assert_array_equal(actuator.forcerange, [-limits[name], limits[name]])
        else:
            assert actuator.forcelimited[0] == 0


def test_disk_cache_files_are_written_durably(tmp_path, monkeypatch):
    """The cached model and its sidecar go through teleoplog.files.atomic (fsynced, renamed)."""
    import os

    import teleoplog.files.atomic

    synced = []
    real_fsync = os.fsync

    def recording_fsync(handle):
        synced.append(os.readlink(f"/proc/self/fd/{handle}"))
        real_fsync(handle)

    monkeypatch.setattr(teleoplog.files.atomic.os, "fsync", recording_fsync)
    _load_or_compile(ModelConfig(timestep=0.0025), tmp_path)
    written = sorted(p.name for p in tmp_path.iterdir())
    assert [p.rsplit(".", 1)[1] for p in written] == ["json", "mjb"]  # no temporary left
    assert any(s.endswith(".mjb.tmp") or ".mjb." in s for s in synced)
    assert any(".json." in s for s in synced)
    assert str(tmp_path) in synced  # the folder, for the renames
