"""The machine a benchmark ran on, recorded in every report.

Absolute speeds differ up to 3x between machines of the same kind, so a report names the
machine and speed goals are stated as ratios measured in one run.
"""

from __future__ import annotations

import os
import platform
import sys


def machine_info() -> dict[str, object]:
    """Describe the machine a benchmark ran on.

    Returns:
        ``platform``, ``python`` (version), ``processor`` and ``cpus`` (logical CPUs).
    """
    return {
        "platform": platform.platform(),
        "python": sys.version.split()[0],
        "processor": platform.processor() or platform.machine(),
        "cpus": os.cpu_count(),
    }
