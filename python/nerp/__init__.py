"""nerp: neural rearrangement planning (NeRP, Qureshi et al.) from RGB-D frames.

    import nerp
    p = nerp.Planner("models/default/core", "models/default/collision", "configs/plan/nerp.yaml")
    s = p.start(target_rgb, target_depth, camera)   # numpy arrays, camera.json's keys
    a = s.step(rgb, depth, last_ok=None)            # dict: the fields of action.json
    env = nerp.Env("runs/val/objects-5", 0)         # a simulated cell for closed loops

Arrays: rgb (H, W, 3) uint8; depth (H, W) float metres or uint16 x camera["depth_scale"];
camera: {"fx", "fy", "cx", "cy", optional "depth_scale", "T_base_camera" (4x4)}. Errors raise
nerp.Error (a ValueError) with nerp's message. See README "Use it on your robot".
"""
from ._nerp import Dataset, Env, Error, Planner, Session, __version__

__all__ = ["Planner", "Session", "Dataset", "Env", "Error", "__version__"]
