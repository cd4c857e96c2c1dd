import json
import zipfile

import numpy as np
import pytest
from synthetic_promp import SEGMENTATION, replay

from teleoplog.errors import ModelError
from teleoplog.predict.factory import make_predictor
from teleoplog.promp import FORMAT_VERSION, ProMPModel, TrainConfig, train_model


def _arrays(path):
    with np.load(path, allow_pickle=False) as archive:
        return {name: archive[name] for name in archive.files}


def test_round_trip_keeps_everything_and_predicts_identically(tmp_path, trained_model,
                                                              training_motions, test_motions):
    path = tmp_path / "model.npz"
    trained_model.save(path)
    loaded = ProMPModel.load(path)
    assert loaded.header() == trained_model.header()
    for a, b in zip(loaded.tasks, trained_model.tasks, strict=True):
        np.testing.assert_array_equal(a.weight_mean, b.weight_mean)
        np.testing.assert_array_equal(a.weight_cov, b.weight_cov)
        np.testing.assert_array_equal(a.alphas, b.alphas)
    header = json.loads(str(_arrays(path)["header"][()]))
    assert header["format_version"] == FORMAT_VERSION
    assert header["training_files"] == sorted({m.demo.source for m in training_motions})
    assert [t["name"] for t in header["tasks"]] == ["pick_box", "reach_high", "reach_low"]
    demo = test_motions[0].demo
    before = replay(make_predictor("promp", trained_model), demo, 300_000_000, 300_000_000)
    after = replay(make_predictor("promp", loaded), demo, 300_000_000, 300_000_000)
    for x, y in zip(before.outputs, after.outputs, strict=True):
        assert x.mode == y.mode
        if x.reference is not None:
            np.testing.assert_array_equal(x.reference, y.reference)


def test_joint_covariance_round_trip(tmp_path, training_motions):
    model = train_model([m.demo for m in training_motions[:4]] +
                        [m.demo for m in training_motions[-4:]],
                        TrainConfig(n_basis=8, joint_covariance=True,
                                    segmentation=SEGMENTATION))
    path = tmp_path / "joint.npz"
    model.save(path)
    loaded = ProMPModel.load(path)
    assert loaded.has_joint_covariance
    np.testing.assert_array_equal(loaded.tasks[0].joint_weight_cov,
                                  model.tasks[0].joint_weight_cov)


def _rewrite(path, target, change):
    arrays = _arrays(path)
    change(arrays)
    with open(target, "wb") as stream:
        np.savez(stream, **arrays)


def _header_change(**updates):
    def change(arrays):
        header = json.loads(str(arrays["header"][()]))
        header.update(updates)
        arrays["header"] = np.array(json.dumps(header))
    return change


@pytest.mark.parametrize("change,message", [
    (_header_change(format_version=FORMAT_VERSION + 1), "newer"),
    (_header_change(format="something-else"), "not a teleoplog model"),
    (_header_change(format_version="1"), "format_version"),
    (lambda a: a.pop("task0_weight_cov"), "missing array task0_weight_cov"),
    (lambda a: a.__setitem__("task1_weight_mean", a["task1_weight_mean"][:, :3]), "expected"),
    (lambda a: a.__setitem__("task0_weight_mean", a["task0_weight_mean"] * np.nan), "NaN"),
    (lambda a: a.__setitem__("header", np.array("{not json")), "malformed"),
    (lambda a: a.pop("header"), "no header"),
    (lambda a: a.__setitem__("task0_weight_cov", np.array([{"evil": 1}], dtype=object)),
     "not a teleoplog model file"),
    (_header_change(channel_scales=[1.0]), "channel_scales"),
])
def test_bad_model_files_raise_one_line_model_errors(tmp_path, trained_model, change,
                                                     message):
    good = tmp_path / "good.npz"
    trained_model.save(good)
    bad = tmp_path / "bad.npz"
    _rewrite(good, bad, change)
    with pytest.raises(ModelError, match=message) as error:
        ProMPModel.load(bad)
    assert "\n" not in str(error.value)


def test_missing_and_non_archive_files(tmp_path):
    with pytest.raises(ModelError, match="not found"):
        ProMPModel.load(tmp_path / "absent.npz")
    garbage = tmp_path / "garbage.npz"
    garbage.write_bytes(b"this is not a zip archive")
    with pytest.raises(ModelError, match="not a teleoplog model file"):
        ProMPModel.load(garbage)
    truncated = tmp_path / "truncated.npz"
    with zipfile.ZipFile(truncated, "w") as archive:
        archive.writestr("header.npy", b"\x93NUMPY broken")
    with pytest.raises(ModelError):
        ProMPModel.load(truncated)
