"""Check what a loaded model holds, as the constructor checks what it is given: a file edited by
hand, or damaged, must not train or act with a discount of 1.5, a learning rate of 7 or NaN in its
table."""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import numpy as np

from sb3_traces.common import scale_free
from sb3_traces.common.validation import check_epsilon, check_gamma, check_learning_rate, check_relative_temperature


def check_loaded_model(model: Any, path: Any, overridden: Iterable[str] = ()) -> None:
    """Raise a ValueError naming ``path`` and the bad value if the settings or the table of a
    loaded tabular ``model`` are not what the constructor would accept. Settings named in
    ``overridden`` (``load``'s ``custom_objects``: rl-zoo3's enjoy sets ``learning_rate=0`` to
    act without learning) are the caller's, not the file's, and are not checked."""
    name, overridden = type(model).__name__, set(overridden)
    checks = {"gamma": check_gamma, "learning_rate": check_learning_rate,
              "temperature": scale_free.check_temperature_setting, "epsilon": check_epsilon,
              "relative_temperature": check_relative_temperature, "q_init": scale_free.resolve_q_init}
    try:
        for setting, check in checks.items():
            if setting not in overridden:
                check(getattr(model, setting), name)
    except (TypeError, ValueError) as error:
        raise ValueError(f"{path} holds settings {name} refuses ({error}): the file was edited or is damaged. "
                         "Save the model again from its run, or fix the value in the file") from error
    for entry, tensor in model.policy.state_dict().items():
        values = tensor.detach().cpu().numpy()
        if not np.all(np.isfinite(values)):
            bad = int(np.size(values) - np.count_nonzero(np.isfinite(values)))
            raise ValueError(f"{path} holds a table with {bad} non-finite entries in {entry} (NaN or inf): the file "
                             "was edited or is damaged, or it was saved after a run that diverged. Save it again "
                             "from a sound run")
