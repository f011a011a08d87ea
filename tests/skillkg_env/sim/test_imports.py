"""The simulation and the graph-learning stack load together in one process."""

from __future__ import annotations

import subprocess
import sys


def test_sim_then_torch_geometric_in_one_process() -> None:
    code = (
        "import skillkg_env.sim, dm_control._render, torch_geometric, mujoco\n"
        "m = mujoco.MjModel.from_xml_string(\"<mujoco><worldbody><geom name='g' size='.1'/>"
        '</worldbody></mujoco>")\n'
        "print(mujoco.Renderer(m, 32, 32).render().shape)\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=False
    )
    assert done.returncode == 0, done.stderr[-2000:]
    assert "(32, 32, 3)" in done.stdout
