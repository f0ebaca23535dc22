"""Input tools. Each reports what the user drew through its signals and changes nothing."""

from .base import Tool
from .insert import InsertVertexTool
from .polyline import PolylineTool
from .region import RegionTool
from .select import SelectTool

__all__ = ["Tool", "InsertVertexTool", "PolylineTool", "RegionTool", "SelectTool"]
