"""The novel-object generator: validity, determinism, physical plausibility and the levels."""

from __future__ import annotations

import math

import pytest

from kg.makedrink import build_make_drink_kb, ground_truth, parse_catalogue
from kg.makedrink.model import GRAPH_ATTRIBUTES
from kg.makedrink.novel import LEVELS, NovelCatalogue, capacity, generate_novel
from kg.makedrink.oracle import oracle_bound, solves
from kg.makedrink.physical import limits_of, package_mass, rounded_mass
from kg.makedrink.rules import NoRuleError, plan_for
from kg.makedrink.vocabulary import load_vocabulary

N = 10
DRY = ("powder", "granules", "leaves")


@pytest.fixture(scope="module")
def vocabulary():
    return load_vocabulary()


@pytest.fixture(scope="module")
def made() -> dict[str, NovelCatalogue]:
    return {level: generate_novel(0, N, level) for level in LEVELS}


def _new(novel: NovelCatalogue):
    return [novel.catalogue.beverages[k] for k in novel.beverages]


def test_same_seed_same_bytes_other_seed_other_file(made) -> None:
    for level in LEVELS:
        assert generate_novel(0, N, level).text == made[level].text
    assert generate_novel(1, N, "recombined").text != made["recombined"].text


def test_text_parses_to_the_same_catalogue(made) -> None:
    for novel in made.values():
        again = parse_catalogue(novel.text, "again.toml")
        assert again.beverages == novel.catalogue.beverages
        assert again.templates == novel.catalogue.templates


@pytest.mark.parametrize("level", LEVELS)
def test_priors_unchanged(made, catalogue, level: str) -> None:
    novel = made[level].catalogue
    assert [t.key for t in novel.priors()] == [t.key for t in catalogue.priors()]
    for prior in catalogue.priors():
        assert novel.templates[prior.key] == prior
        assert ground_truth(novel, prior.key) == ground_truth(catalogue, prior.key)
        for key in prior.beverages:
            assert novel.beverages[key] == catalogue.beverages[key]
    assert novel.rules == catalogue.rules
    assert novel.skills == catalogue.skills and novel.actions == catalogue.actions
    kept = {b for t in catalogue.priors() for b in t.beverages}
    assert set(novel.beverages) == kept | set(made[level].beverages)


@pytest.mark.parametrize("level", LEVELS)
def test_new_names_never_packaged(made, catalogue, level: str) -> None:
    labels = {b.label for b in catalogue.beverages.values()}
    new = _new(made[level])
    assert len(new) == N
    for bev in new:
        assert bev.key not in catalogue.beverages and bev.label not in labels
    assert len({b.label for b in new}) == N


def test_some_beverages_in_new_categories(made, catalogue) -> None:
    categories = {b.category for b in _new(made["recombined"])}
    assert categories - set(catalogue.categories)
    assert set(made["recombined"].catalogue.categories) >= categories


@pytest.mark.parametrize("level", LEVELS)
def test_a_test_for_every_task_type_that_applies(made, level: str) -> None:
    novel = made[level]
    cat = novel.catalogue
    assert 22 <= len(novel.tests) <= 30  # ~25 tests from 10 beverages
    for bev in _new(novel):
        mine = {t.task_type for t in cat.tests() if t.beverages == (bev.key,)}
        applies = set()
        for task_type in cat.task_types:
            try:
                plan_for(cat, task_type, bev.key)
                applies.add(task_type)
            except NoRuleError:
                pass
        assert mine == applies
        assert ("Make_Drink" in mine) == (bev.form in DRY)
    assert oracle_bound(cat).bound == 1.0
    for test in cat.tests():  # some prior of its own type solves every test
        assert any(solves(cat, p, test) for p in cat.priors(test.task_type))


def test_sizes_and_masses_are_physical(made, catalogue, vocabulary) -> None:
    limits = limits_of(catalogue)
    for novel in made.values():
        for bev in _new(novel):
            spec = vocabulary.packagings[bev.packaging]
            assert bev.shape == spec.shape and bev.material in spec.walls
            assert bev.form in spec.forms
            axes = dict(zip(("x", "y", "z"), bev.size, strict=True))
            named = (
                {"diameter": axes["x"], "height": axes["z"]}
                if spec.shape == "cylinder"
                else {"width": axes["x"], "depth": axes["y"], "height": axes["z"]}
            )
            for axis, (low, high) in spec.ranges.items():
                assert low <= named[axis] <= high, (bev.key, axis)
            if spec.grip != "none":
                assert named[spec.grip] <= limits.stroke - vocabulary.stroke_margin
            formula = package_mass(vocabulary, bev.packaging, bev.form, bev.material, bev.size)
            assert bev.mass == rounded_mass(formula) and 0 < bev.mass < limits.payload
            assert max(bev.size[:2]) <= limits.footprint


def test_mass_formula_matches_the_packaged_beverages(catalogue, vocabulary) -> None:
    ratios = {}
    for bev in catalogue.beverages.values():
        formula = package_mass(vocabulary, bev.packaging, bev.form, bev.material, bev.size)
        ratios[bev.key] = formula / bev.mass
    assert all(1 / 3 <= r <= 3 for r in ratios.values()), ratios
    assert 0.7 <= math.exp(sum(math.log(r) for r in ratios.values()) / len(ratios)) <= 1.3


def test_generated_ranges_cover_the_packaged_masses(made, catalogue) -> None:
    for packaging in ("jar", "tin", "sachet", "can", "bottle", "carton", "tea_bag"):
        packaged = [b.mass for b in catalogue.beverages.values() if b.packaging == packaging]
        for novel in made.values():
            for bev in _new(novel):
                if bev.packaging == packaging:
                    assert min(packaged) / 3 <= bev.mass <= max(packaged) * 3, bev.key


def test_distractors_point_to_a_wrong_prior(made) -> None:
    cat = made["distractors"].catalogue
    for bev in _new(made["distractors"]):
        tests = [t for t in cat.tests() if t.beverages == (bev.key,)]
        misled = 0
        for test in tests:
            same = [
                p
                for p in cat.priors(test.task_type)
                if cat.beverages[p.beverages[0]].category == bev.category
            ]
            misled += bool(same) and not any(solves(cat, p, test) for p in same)
        assert misled >= 1, bev.key
        variety = bev.key.removeprefix(f"{bev.category}_").replace("_", " ")
        assert bev.label == f"{variety} {cat.categories[bev.category].label}"  # no handling words
    # choosing by category is right far less often than on recombined beverages
    baseline = oracle_bound(cat).category_baseline
    assert baseline < 0.35 < oracle_bound(made["recombined"].catalogue).category_baseline


def test_text_only_keeps_form_and_packaging_as_text(made) -> None:
    novel = made["text-only"]
    cat = novel.catalogue
    kb = build_make_drink_kb(cat)
    hidden = [b for b in _new(novel) if b.not_in_graph]
    assert len(hidden) == round(load_vocabulary().text_only_share * N)
    for bev in hidden:
        assert bev.not_in_graph == ("form", "packaging")
        assert kb.neighbours(bev.name, "form") == [] and kb.neighbours(bev.name, "packaging") == []
        text = kb.get_entity(bev.name).description
        packaging = cat.packagings[bev.packaging]
        assert cat.forms[bev.form].description in text and packaging.description in text
        for affordance in packaging.affords:
            assert cat.affordances[affordance].description in text
        assert packaging.label not in bev.label
    # the same seed draws the same beverages as `recombined`: only the graph and text differ
    plain = made["recombined"].catalogue
    assert novel.tests == made["recombined"].tests
    for key in novel.beverages:
        a, b = cat.beverages[key], plain.beverages[key]
        assert (a.form, a.packaging, a.size, a.mass, a.colour) == (
            b.form, b.packaging, b.size, b.mass, b.colour
        )  # fmt: skip
    for test in novel.tests:
        assert ground_truth(cat, test) == ground_truth(plain, test)


def test_partial_removes_a_share_of_all_attribute_edges(made) -> None:
    novel = made["partial"]
    kb = build_make_drink_kb(novel.catalogue)
    missing = [
        (bev.key, attribute)
        for bev in _new(novel)
        for attribute in GRAPH_ATTRIBUTES
        if not kb.neighbours(bev.name, attribute)
    ]
    assert len(missing) == round(load_vocabulary().partial_share * 4 * N)
    assert missing == [(b.key, a) for b in _new(novel) for a in b.not_in_graph]
    assert len({key for key, _ in missing}) > 1  # spread over beverages
    for bev in _new(novel):
        form_words = load_vocabulary().forms[bev.form].label.replace("{name}", "").strip()
        if "form" in bev.not_in_graph and form_words:
            assert form_words not in bev.label
        assert "Its packaging" not in bev.description
    for test in novel.tests:
        assert ground_truth(novel.catalogue, test) == ground_truth(
            made["recombined"].catalogue, test
        )


def test_capacity(catalogue, vocabulary) -> None:
    assert capacity(vocabulary, catalogue, "recombined") == 96  # 12 categories x 8 varieties
    assert capacity(vocabulary, catalogue, "distractors") == 32  # the priors' 4 categories
    big = generate_novel(3, 32, "distractors")
    assert len(big.beverages) == 32 and oracle_bound(big.catalogue).bound == 1.0
