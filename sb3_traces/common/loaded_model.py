"""Check what a loaded model holds, as the constructor checks what it is given: a file edited by
hand, or damaged, must not train or act with a discount of 1.5, a learning rate of 7 or NaN in its
table."""

from __future__ import annotations

from typing import Any

import numpy as np

from sb3_traces.common import exploration as scale_free
from sb3_traces.common.validation import check_epsilon, check_gamma, check_learning_rate, check_relative_temperature


def check_loaded_model(model: Any, path: Any) -> None:
    """Raise a ValueError naming ``path`` and the bad value if the settings or the table of a
    loaded tabular ``model`` are not what the constructor would accept."""
    name = type(model).__name__
    try:
        check_gamma(model.gamma, name)
        check_learning_rate(model.learning_rate, name)
        scale_free.check_temperature_setting(model.temperature, name)
        check_epsilon(model.epsilon, name)
        check_relative_temperature(model.relative_temperature, name)
        scale_free.resolve_q_init(model.q_init, name)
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
