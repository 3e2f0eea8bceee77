"""smallsize: a Python RoboCup Small Size League team controller on the CMDragons architecture."""

__version__ = "0.1.0"
