"""midca: a metacognitive, integrated dual-cycle architecture for goal reasoning."""
__version__ = "0.1.0"
