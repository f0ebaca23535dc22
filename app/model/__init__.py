"""The app's model, with no Qt (tests/app/test_model_no_qt.py keeps it so): the edited
geometry and its edits (geometry, geom_ops, contacts), its undo history (history), the
document that holds both with its file (document), the mesh on screen with its statistics
(session), what the views draw of a mesh (mesh_data) and the stepping session through the
core's refinement (stepping). The Qt side (app.document, app.stepper, the window's
controllers) wraps these and draws them.
"""
