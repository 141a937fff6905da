"""rl-zoo3 hyper-parameters of ``boxes_sl`` (``--conf-file sb3_traces.zoo.hyperparams.boxes_sl``); see the package."""

from sb3_traces.zoo.hyperparams import for_algorithm

hyperparams = for_algorithm("boxes_sl")
