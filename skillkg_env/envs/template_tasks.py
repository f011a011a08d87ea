"""The registered template-selection environments, one per task type and one for all.

Each is :class:`~skillkg_env.envs.template_env.TemplateSelectionEnv` with its ``ENV_ID`` and
the ``TASK_TYPE`` it samples; the registrations in :mod:`skillkg_env` point here.
"""

from __future__ import annotations

from typing import ClassVar

from skillkg_env.envs.template_env import TemplateSelectionEnv


class PourEnv(TemplateSelectionEnv):
    """Choose a prior for a Pour_Drink task (put a beverage into the cup).

    ## Description
    :class:`TemplateSelectionEnv` restricted to ``Pour_Drink`` tasks: 9 tests
    (``split="test"``, default) or 3 priors (``"train"``) with the packaged catalogue.

    ## Action Space
    ``Discrete(n_priors)``: every prior template (9), of any task type.

    ## Observation Space
    As :class:`TemplateSelectionEnv` (``dict`` padded arrays or ``graph``).

    ## Rewards
    ``execution_success`` (1.0) + ``sequence_correct`` (0.0), in ``info["reward_terms"]``.

    ## Success Conditions
    The cup contains the beverage and the hand is empty after the transferred sequence.

    ## Randomizations
    The Pour_Drink task of the split, drawn with ``np_random``.

    ## Episode End
    Terminated after one step.

    ## Arguments
    As :class:`TemplateSelectionEnv`.

    ## Version History
    * v0: initial version.
    """

    ENV_ID: ClassVar[str] = "SkillKG/Pour-v0"
    TASK_TYPE: ClassVar[str | None] = "Pour_Drink"


class StirEnv(TemplateSelectionEnv):
    """Choose a prior for a Stir_Drink task (mix the drink already poured into the cup).

    ## Description
    :class:`TemplateSelectionEnv` restricted to ``Stir_Drink`` tasks: 9 tests or 3 priors.
    The task starts with the beverage poured (and hot water added for a dry one).

    ## Action Space
    ``Discrete(n_priors)``: every prior template (9), of any task type.

    ## Observation Space
    As :class:`TemplateSelectionEnv`.

    ## Rewards
    ``execution_success`` (1.0) + ``sequence_correct`` (0.0), in ``info["reward_terms"]``.

    ## Success Conditions
    The cup's content is mixed and the hand is empty.

    ## Randomizations
    The Stir_Drink task of the split, drawn with ``np_random``.

    ## Episode End
    Terminated after one step.

    ## Arguments
    As :class:`TemplateSelectionEnv`.

    ## Version History
    * v0: initial version.
    """

    ENV_ID: ClassVar[str] = "SkillKG/Stir-v0"
    TASK_TYPE: ClassVar[str | None] = "Stir_Drink"


class MakeDrinkEnv(TemplateSelectionEnv):
    """Choose a prior for a Make_Drink task (beverage into the cup, hot water, mix).

    ## Description
    :class:`TemplateSelectionEnv` restricted to ``Make_Drink`` tasks: 9 tests or 3 priors.

    ## Action Space
    ``Discrete(n_priors)``: every prior template (9), of any task type.

    ## Observation Space
    As :class:`TemplateSelectionEnv`.

    ## Rewards
    ``execution_success`` (1.0) + ``sequence_correct`` (0.0), in ``info["reward_terms"]``.

    ## Success Conditions
    The cup contains the beverage and water, its content is mixed and the hand is empty.

    ## Randomizations
    The Make_Drink task of the split, drawn with ``np_random``.

    ## Episode End
    Terminated after one step.

    ## Arguments
    As :class:`TemplateSelectionEnv`.

    ## Version History
    * v0: initial version.
    """

    ENV_ID: ClassVar[str] = "SkillKG/MakeDrink-v0"
    TASK_TYPE: ClassVar[str | None] = "Make_Drink"


class AllTasksEnv(TemplateSelectionEnv):
    """Choose a prior for any make-drink task: the paper's 27-test skill-transfer benchmark.

    ## Description
    :class:`TemplateSelectionEnv` over every task type: 27 tests (default), 9 priors or all 36.

    ## Action Space
    ``Discrete(n_priors)``: every prior template (9).

    ## Observation Space
    As :class:`TemplateSelectionEnv`.

    ## Rewards
    ``execution_success`` (1.0) + ``sequence_correct`` (0.0), in ``info["reward_terms"]``.

    ## Success Conditions
    The task type's goal holds after the transferred sequence.

    ## Randomizations
    The task of the split, drawn with ``np_random``.

    ## Episode End
    Terminated after one step.

    ## Arguments
    As :class:`TemplateSelectionEnv`.

    ## Version History
    * v0: initial version.
    """

    ENV_ID: ClassVar[str] = "SkillKG/AllTasks-v0"
    TASK_TYPE: ClassVar[str | None] = None
