"""Dock panels: layers with their legend, statistics with the angle histogram, vertices."""

from .layers_panel import LayersPanel
from .statistics import StatisticsPanel
from .vertex_table import VertexTable

__all__ = ["LayersPanel", "StatisticsPanel", "VertexTable"]
