"""The physics execution backend: :class:`PhysicsExecutor` runs action sequences in MuJoCo.

Registered as ``execution="physics"``: :func:`skillkg_env.execution.registry.physics_executor`
imports this module when an environment first asks for physics.
:meth:`PhysicsExecutor.execute` builds the task's world
(:func:`~skillkg_env.sim.world.build.build_world`, randomised by the seed), runs the steps'
primitives in order (:func:`~skillkg_env.sim.primitives.dispatch.run_step`) until one fails, and
checks the task's goal on the final state (:func:`~skillkg_env.sim.goals.checks.check_goal`).

Failure reasons are ``"<kind>: <detail>"``: a primitive's kind
(:data:`~skillkg_env.sim.motion.errors.REASONS`: ``ik_unreachable``, ``plan_failed``,
``grasp_failed``, ``not_holding``, ``dropped``, ``spilled``, ``collision``, ``timeout``,
``unstable``, ``nothing_scooped``), ``unknown_action``, ``invalid_step``, or ``goal_not_met``
with what the goal check found. The result's ``checks`` say which of the goal's conditions
held, each declared ``measured`` or ``rule`` (:mod:`skillkg_env.sim.goals.checks`). A
diverging simulation (non-finite state, a MuJoCo bad-qpos/qvel/qacc
warning) ends the execution as ``unstable``, never as an exception; so does a MuJoCo error.

Determinism: the world, its randomisation and every motion depend on the seed only (the joint
planner's deterministic strategies come first; :attr:`PhysicsExecutor.random_plans` counts
the rare plans that needed OMPL's process-wide random generator).
"""

from __future__ import annotations

import gc
import time
from collections.abc import Callable, Sequence

import mujoco
import numpy as np

from kg.store.base import ActionStep
from skillkg_env.execution.base import (
    CheckOutcome,
    ExecutionResult,
    ExecutorContext,
    StepOutcome,
)
from skillkg_env.sim import goals
from skillkg_env.sim.motion.robot import Robot
from skillkg_env.sim.primitives.dispatch import PrimitiveOutcome, run_step
from skillkg_env.sim.render import VIDEO_FPS, FrameRenderer, VideoRecorder
from skillkg_env.sim.robot.control import divergence_count
from skillkg_env.sim.world.build import World, build_world
from skillkg_env.sim.world.randomization import Randomization
from skillkg_env.sim.world.validate import check_catalogue

MAX_SIM_TIME = 240.0  # s, simulated time budget of one execution

WorldHook = Callable[[World], None]


def _diverged(world: World) -> bool:
    data = world.data
    if divergence_count(data):
        return True
    return not (np.all(np.isfinite(data.qpos)) and np.all(np.isfinite(data.qvel)))


class PhysicsExecutor:
    """Executes make-drink action sequences in the MuJoCo simulation.

    Args:
        context: The environment's catalogue and knowledge base (and render mode).
        randomization: Per-trial randomisation ranges (default
            :class:`~skillkg_env.sim.world.randomization.Randomization`).
        record_video: Film every execution (:attr:`video`).
        fps: Frames per second of simulated time of the film.
        on_world: Called with each new world before anything runs (tests use it to disturb
            the start state).

    Raises:
        DataFormatError: If the catalogue describes a tool or package the simulation cannot
            build (:func:`~skillkg_env.sim.world.validate.check_catalogue`), before anything
            is simulated.
    """

    def __init__(
        self,
        context: ExecutorContext,
        *,
        randomization: Randomization | None = None,
        record_video: bool = False,
        fps: int = VIDEO_FPS,
        on_world: WorldHook | None = None,
    ) -> None:
        check_catalogue(context.catalogue)
        self.catalogue = context.catalogue
        self.render_mode = context.render_mode
        self.randomization = randomization
        self.record_video = record_video
        self.fps = fps
        self.on_world = on_world
        self.world: World | None = None
        self.robot: Robot | None = None
        self.trace: goals.Trace | None = None
        self.video: VideoRecorder | None = None
        self.last_goal: goals.GoalResult | None = None
        self.random_plans = 0
        self._initial: dict[str, int] = {}
        self._renderer: FrameRenderer | None = None
        self._index = 0
        self._failed = False

    # ------------------------------------------------------------ protocol
    def execute(
        self, task: str, steps: Sequence[ActionStep], seed: int | None = None
    ) -> ExecutionResult:
        """Run ``steps`` for ``task`` in a fresh world of trial ``seed`` (see the module doc)."""
        wall = time.perf_counter()
        self.begin(task, seed)
        outcomes = []
        reason = None
        for step in steps:
            outcome = self.step(step)
            outcomes.append(outcome)
            if not outcome.success:
                reason = outcome.failure_reason
                break
        goal = self.check()
        unmet = goal.unmet
        if reason is None and not goal.satisfied:
            reason = f"goal_not_met: {'; '.join(unmet)}"
        world = self.world
        return ExecutionResult(
            success=reason is None,
            failure_reason=reason,
            steps=tuple(outcomes),
            sim_time_s=float(world.data.time),
            wall_time_s=time.perf_counter() - wall,
            unmet_goal=unmet,
            final_state=None,
            checks=tuple(CheckOutcome(c.name, c.kind, c.passed) for c in goal.checks),
        )

    def begin(self, task: str, seed: int | None = None) -> None:
        """Build the task's world for trial ``seed`` (the arm at home, nothing moved yet)."""
        self.close_video()
        # The previous episode's world, robot and observers refer to one another (cycles that
        # hold MjModel/MjData copies of several MB); collect them now rather than whenever the
        # cyclic collector next runs, or a long run's memory grows by an episode's worth each
        # time (``skillkg bench soak --runs physics``: +120 MB over 36 episodes after warm-up
        # before this and the bounded scene cache of ``world.build``, +7.8 MB over 90 after).
        self.world = self.robot = self.trace = self.video = None
        gc.collect()
        self.world = world = build_world(self.catalogue, task, seed, self.randomization)
        if self.on_world is not None:
            self.on_world(world)
        self.trace = goals.Trace(world)
        observers = [self.trace]
        if self.record_video:
            self.video = VideoRecorder(world.model, fps=self.fps)
            observers.append(self.video)
        self.robot = Robot(world, observers)
        self._initial = goals.start_counts(world)
        self._index = 0
        self._failed = False
        self._renderer = None

    def step(self, step: ActionStep) -> StepOutcome:
        """Run one step on the current world (after :meth:`begin`).

        Unlike the symbolic backend, a failed step leaves the world as physics left it (an
        object knocked over stays knocked over); after an ``unstable`` step every further
        step fails the same way.
        """
        if self.world is None or self.robot is None:
            raise RuntimeError("call begin(task, seed) before step()")
        index = self._index
        self._index += 1
        if self._failed:
            return StepOutcome(index, step.describe(), False, "unstable: the simulation diverged")
        if self.world.data.time > MAX_SIM_TIME:
            return StepOutcome(
                index, step.describe(), False, f"timeout: over {MAX_SIM_TIME:.0f} s simulated"
            )
        outcome = self._run(step)
        self.random_plans = self.robot.random_plans
        return StepOutcome(
            index, step.describe(), outcome.success, outcome.reason, round(outcome.sim_time_s, 4)
        )

    def _run(self, step: ActionStep) -> PrimitiveOutcome:
        world = self.world
        start = world.data.time
        if _diverged(world):
            self._failed = True
            return PrimitiveOutcome(False, "unstable: the state diverged before the step", 0.0)
        try:
            outcome = run_step(self.robot, step)
        except (mujoco.FatalError, FloatingPointError, np.linalg.LinAlgError) as error:
            outcome = PrimitiveOutcome(False, f"unstable: {error}", world.data.time - start)
        if outcome.reason is not None and outcome.reason.startswith("unstable"):
            self._failed = True
        elif _diverged(world):
            self._failed = True
            outcome = PrimitiveOutcome(
                False, "unstable: the simulation diverged", world.data.time - start
            )
        return outcome

    def check(self) -> goals.GoalResult:
        """The goal check of the current world."""
        if self.world is None or self.trace is None:
            raise RuntimeError("call begin(task, seed) first")
        if self._failed:
            self.last_goal = goals.GoalResult(False, ("the simulation diverged",), {})
        else:
            self.last_goal = goals.check_goal(self.world, self.trace, self._initial)
        return self.last_goal

    def render(self) -> np.ndarray | None:
        """An RGB frame of the current world from the front camera (``None`` before any)."""
        if self.world is None:
            return None
        if self._renderer is None:
            self._renderer = FrameRenderer(self.world.model)
        return self._renderer.frame(self.world.data)

    def close(self) -> None:
        """Release the renderers."""
        self.close_video()
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def close_video(self) -> None:
        """Release the video recorder's renderer (its frames stay)."""
        if self.video is not None:
            self.video.close()

    def final_state(self) -> dict[str, object]:
        """A compact, comparable summary of the current physical state (for determinism)."""
        world = self.world
        if world is None:
            return {}
        return {
            "time": float(world.data.time),
            "qpos": world.data.qpos.copy(),
            "measures": self.last_goal.measures if self.last_goal else {},
        }
