"""Image-based level-set DEM (DESIGN §4; paper §2.1.2-2.1.4, eqs 1-7).

    model = build_model(shapes, grain_shape, DemParameters(...), walls=box_walls(size))
    state = initial_state(model, x, q)
    solver = DemSolver(model); solver.step(state)
"""

from .model import DemModel, DemParameters, box_walls, build_model
from .solver import DemSolver, DemState, initial_state

__all__ = ["DemModel", "DemParameters", "DemSolver", "DemState", "box_walls", "build_model", "initial_state"]
