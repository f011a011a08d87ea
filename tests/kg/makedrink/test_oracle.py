from __future__ import annotations

from kg.makedrink import category_baseline, oracle_bound


def test_oracle_bound_is_one(catalogue) -> None:
    result = oracle_bound(catalogue)
    assert result.bound == 1.0
    assert dict(result.per_task_type) == {"Pour_Drink": 1.0, "Stir_Drink": 1.0, "Make_Drink": 1.0}
    assert len(result.outcomes) == 27
    assert all(o.solvers for o in result.outcomes)


def test_best_priors(catalogue) -> None:
    best = oracle_bound(catalogue).best_prior
    assert best["Pour_Coffee_e"] == "Pour_Soda_a"  # a can is poured like a can
    assert best["Pour_Tea_d"] == "Pour_Coffee_a"  # a jar is scooped like a jar
    assert best["Pour_Coffee_c"] == "Pour_Tea_a"  # a steeping bag is dropped like a tea bag
    assert best["Stir_Milk_e"] == "Stir_Soda_c"  # a sparkling drink is swirled
    assert best["Stir_Coffee_c"] == "Stir_Tea_a"
    assert best["Make_Soda_d"] == "Make_Coffee_b"  # a sachet is poured like a sachet
    assert best["Make_Tea_c"] == "Make_Coffee_a"
    for outcome in oracle_bound(catalogue).outcomes:
        assert catalogue.templates[outcome.best].task_type == outcome.task_type


def test_category_alone_misleads(catalogue) -> None:
    result = oracle_bound(catalogue)
    assert result.category_baseline < 1.0
    assert result.category_baseline == category_baseline(catalogue) == 12 / 27
    wrong = {o.template for o in result.outcomes if not o.category_correct}
    assert {"Pour_Coffee_e", "Pour_Coffee_c", "Stir_Milk_e", "Make_Soda_d"} <= wrong
    choice = {o.template: o.category_choice for o in result.outcomes}
    assert choice["Pour_Milk_a"] == "Pour_Soda_a"  # no milk prior: first prior of the type
