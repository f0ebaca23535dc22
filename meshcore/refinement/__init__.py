"""The refinement's named state: what the compiled loop (meshcore.lepp) and the driver
(meshcore.refine) share, see :mod:`meshcore.refinement.state`."""
