"""The make-drink knowledge: 20 beverages, a UR5 scene, skills, rules and 36 task templates.

The knowledge is data (``data/make_drink.toml``, which a user can copy and extend):
:func:`load_catalogue` validates it, :func:`ground_truth` derives a template's action sequence
from the rules, :func:`build_make_drink_kb` writes it into a knowledge base and
:func:`oracle_bound` measures how many test templates some prior can solve by transfer.
:func:`kg.makedrink.novel.generate_novel` makes catalogues of new beverages for the same priors
at four difficulty levels (``skillkg data novel-catalogue``); twenty are committed in
``data/novel``.
"""

from kg.makedrink.builder import build_make_drink_kb, make_drink_graph
from kg.makedrink.catalogue import default_path, load_catalogue, parse_catalogue
from kg.makedrink.model import Beverage, Catalogue, Template
from kg.makedrink.oracle import OracleResult, category_baseline, oracle_bound
from kg.makedrink.rules import (
    NoRuleError,
    Plan,
    RuleError,
    check_sequence,
    ground_truth,
    ground_truth_for,
    plan_for,
    plan_template,
)

__all__ = [
    "Beverage",
    "Catalogue",
    "NoRuleError",
    "OracleResult",
    "Plan",
    "RuleError",
    "Template",
    "build_make_drink_kb",
    "category_baseline",
    "check_sequence",
    "default_path",
    "ground_truth",
    "ground_truth_for",
    "load_catalogue",
    "make_drink_graph",
    "oracle_bound",
    "parse_catalogue",
    "plan_for",
    "plan_template",
]
