from sb3_traces.boxes_sl.boxes_sl import BoxesSammutLaw

__all__ = ["BoxesSammutLaw"]
