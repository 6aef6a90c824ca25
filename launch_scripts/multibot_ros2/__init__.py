"""Our `ros2` command (see `cli.py`)."""
