from __future__ import annotations

from collections import Counter

from agents.rl.evaluate import run_episodes, summarise_episodes


def test_every_test_task_once_per_trial(template_env):
    tasks = template_env.unwrapped.task_names
    assert len(tasks) == 27
    episodes = run_episodes(lambda obs: 0, template_env, tasks, trials=2, seed=3)
    assert len(episodes) == 54
    assert Counter(e.task for e in episodes) == {t: 2 for t in tasks}
    assert [e.trial for e in episodes] == [0] * 27 + [1] * 27
    assert all(e.length == 1 and e.chosen == "Pour_Soda_a" for e in episodes)
    summary = summarise_episodes(episodes)
    assert summary["n_episodes"] == 54
    # Pour_Soda_a is the right prior for 5 of the 27 test tasks
    assert abs(summary["sequence_accuracy"] - 5 / 27) < 1e-9
    assert set(summary["by_task_type"]) == {"Pour_Drink", "Stir_Drink", "Make_Drink"}
