"""The main window's controllers, each given what it drives and what it calls in its
constructor: editing (tools, selection, edits, problem marks), files (new, open, save,
recent files, autosave and recovery, examples), meshing (batch meshing, the stepping session,
a new mesh on screen and its statistics) and exporting (mesh files, pictures, recordings)."""
