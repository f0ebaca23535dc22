"""Lepp-Delaunay refinement and the nonobtuse-boundary postprocess: the compiled kernels.

The paper's two phases each have their module, and the loop that runs them its own:

- :mod:`~meshcore.refinement.state`: the named state (enums of cases, statuses, where a
  point goes; the slots of the state, parameter and event vectors) and the words shown for
  them;
- :mod:`~meshcore.refinement.lepp`: section 4, targets, the Lepp path, the point, Figure 9's
  boundary rule, the small input angles left alone;
- :mod:`~meshcore.refinement.nonobtuse`: section 5, the case table and one construction per
  case, named after the paper's figure;
- :mod:`~meshcore.refinement.queue`: the two work queues and their targets;
- :mod:`~meshcore.refinement.insertion`: the safety checks and the insertion of a point;
- :mod:`~meshcore.refinement.event`: the plan of a step and the record the app reads;
- :mod:`~meshcore.refinement.loop`: the resumable loop, plan, insert, record, queue.

The driver that owns the arrays and runs the loop with a budget (batch, command line, app)
is :class:`meshcore.refine.Refiner`.
"""
