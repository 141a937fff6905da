"""Loading a model checks its algorithm from the archive's plain JSON before anything is unpickled:
the tabular and deep learners' ``load`` and ``sb3-traces enjoy`` alike (one check,
``sb3_traces/common/saved_by.py``)."""

import base64
import io
import json
import zipfile

import cloudpickle
import pytest

from sb3_traces import CTrace, CTraceDQN, PTraceDQN, QLearning
from sb3_traces.cli import main as cli_main
from tests.core.tiny_envs import TwoStepMDP


class _Payload:
    """Unpickling it creates a file: what a hostile model file could do with any code."""

    def __init__(self, marker):
        self.marker = str(marker)

    def __reduce__(self):
        return open, (self.marker, "w")


def _with_payload(source, target, marker, anonymous=False):
    """Copy the model archive ``source`` to ``target`` with a pickled ``_Payload`` in its data
    (``anonymous``: and without the ``algorithm_name`` our learners record, as another library's)."""
    with zipfile.ZipFile(source) as archive:
        entries = {name: archive.read(name) for name in archive.namelist()}
    data = json.loads(entries["data"])
    if anonymous:
        del data["algorithm_name"]
    data["payload"] = {":type:": "<class '_Payload'>",
                       ":serialized:": base64.b64encode(cloudpickle.dumps(_Payload(marker))).decode()}
    entries["data"] = json.dumps(data).encode()
    with zipfile.ZipFile(target, "w") as archive:
        for name, content in entries.items():
            archive.writestr(name, content)


@pytest.fixture
def hostile_ctrace_file(tmp_path):
    CTrace(TwoStepMDP(), seed=0, exploration="boltzmann", temperature=1.0).save(tmp_path / "plain")
    marker = tmp_path / "code-ran"
    _with_payload(tmp_path / "plain.zip", tmp_path / "hostile.zip", marker)
    return tmp_path / "hostile.zip", marker


def test_a_file_of_another_algorithm_is_refused_before_anything_is_unpickled(hostile_ctrace_file):
    path, marker = hostile_ctrace_file
    with pytest.raises(ValueError, match=r"saved by CTrace, not by QLearning: load it with CTrace.load"):
        QLearning.load(path)
    assert not marker.exists()
    with pytest.raises(ValueError, match="saved by CTrace, not by QLearning"):
        QLearning.load(str(path)[: -len(".zip")])  # the suffix is optional, as in SB3
    with pytest.raises(ValueError, match="saved by CTrace, not by QLearning"):
        QLearning.load(io.BytesIO(path.read_bytes()))  # and a file object works too
    assert not marker.exists()


def test_its_own_class_loads_it_and_a_model_file_is_code(hostile_ctrace_file):
    path, marker = hostile_ctrace_file
    model = CTrace.load(path, env=TwoStepMDP())
    assert model.q_table.shape == (2, 2)
    assert marker.exists()  # why the docstring says: load only files you trust


def test_a_file_that_is_not_a_model_says_so(tmp_path):
    (tmp_path / "notes.zip").write_text("not a zip archive")
    with pytest.raises(ValueError, match="not a saved model"):
        CTrace.load(tmp_path / "notes.zip")
    with zipfile.ZipFile(tmp_path / "odd.zip", "w") as archive:
        archive.writestr("data", "{not json")
    with pytest.raises(ValueError, match="not JSON"):
        CTrace.load(tmp_path / "odd.zip")


def test_a_deep_learner_refuses_another_algorithms_file_before_unpickling(tmp_path):
    CTraceDQN("MlpPolicy", "CartPole-v1", device="cpu").save(tmp_path / "plain")
    marker = tmp_path / "code-ran"
    _with_payload(tmp_path / "plain.zip", tmp_path / "hostile.zip", marker)
    with pytest.raises(ValueError, match="saved by CTraceDQN, not by PTraceDQN: load it with CTraceDQN.load"):
        PTraceDQN.load(tmp_path / "hostile.zip")
    assert not marker.exists()


def test_enjoy_reads_the_algorithm_without_unpickling(tmp_path, capsys):
    """A file that records no algorithm of ours: enjoy asks for --algo, and no pickle has run."""
    CTrace(TwoStepMDP(), seed=0).save(tmp_path / "plain")
    marker = tmp_path / "code-ran"
    _with_payload(tmp_path / "plain.zip", tmp_path / "foreign.zip", marker, anonymous=True)
    assert cli_main(["enjoy", str(tmp_path / "foreign.zip"), "NonMarkov-v0"]) == 2
    assert "pass --algo" in capsys.readouterr().err
    assert not marker.exists()
    (tmp_path / "notes.zip").write_text("not a zip archive")
    assert cli_main(["enjoy", str(tmp_path / "notes.zip"), "NonMarkov-v0"]) == 2
    assert "is a damaged file or not a saved model" in capsys.readouterr().err


@pytest.mark.parametrize("kept", [0.5, 0.9, 0.99])
def test_a_truncated_model_file_is_called_damaged(tmp_path, kept):
    CTrace(TwoStepMDP(), seed=0).save(tmp_path / "whole")
    whole = (tmp_path / "whole.zip").read_bytes()
    (tmp_path / "cut.zip").write_bytes(whole[: int(kept * len(whole))])
    with pytest.raises(ValueError, match=r"cut.zip is a damaged file or not a saved model") as caught:
        CTrace.load(tmp_path / "cut.zip")
    assert "not from sb3_traces" not in str(caught.value)


def _edited(source, target, **changes):
    """Copy a model archive with entries of its data replaced by ``changes`` (plain JSON values)."""
    with zipfile.ZipFile(source) as archive:
        entries = {name: archive.read(name) for name in archive.namelist()}
    data = json.loads(entries["data"])
    data.update(changes)
    entries["data"] = json.dumps(data).encode()
    with zipfile.ZipFile(target, "w") as archive:
        for name, content in entries.items():
            archive.writestr(name, content)


@pytest.mark.parametrize("changes, message", [({"gamma": 1.5}, r"gamma must be in \[0, 1\), got 1.5"),
                                              ({"learning_rate": 7}, r"learning_rate \(beta\) must be in \(0, 1\], got 7")])
def test_a_loaded_models_settings_are_checked_as_the_constructors(tmp_path, changes, message):
    CTrace(TwoStepMDP(), seed=0).save(tmp_path / "plain")
    _edited(tmp_path / "plain.zip", tmp_path / "edited.zip", **changes)
    with pytest.raises(ValueError, match=rf"edited.zip holds settings CTrace refuses .*{message}"):
        CTrace.load(tmp_path / "edited.zip")


def test_a_loaded_table_with_nan_is_refused(tmp_path):
    model = CTrace(TwoStepMDP(), seed=0)
    model.q_table[1, 0] = float("nan")
    model.save(tmp_path / "nan")
    with pytest.raises(ValueError, match=r"nan.zip holds a table with 1 non-finite entries"):
        CTrace.load(tmp_path / "nan.zip")


def test_a_setting_the_caller_overrides_at_load_is_not_the_files(tmp_path):
    """rl-zoo3's enjoy loads with learning_rate=0 (act, never learn): the caller's choice, not a damaged file."""
    CTrace(TwoStepMDP(), seed=0).save(tmp_path / "plain")
    model = CTrace.load(tmp_path / "plain.zip", custom_objects={"learning_rate": 0.0, "lr_schedule": lambda _: 0.0})
    assert model.learning_rate == 0.0
