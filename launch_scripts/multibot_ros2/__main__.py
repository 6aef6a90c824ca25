import os
import sys

from .cli import main

try:
    sys.exit(main())
except BrokenPipeError:  # `ros2 ... | head`: stop quietly, as ros2cli does
    os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    sys.exit(0)
