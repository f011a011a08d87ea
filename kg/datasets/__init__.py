"""SkillKG datasets: loaders for the published layouts, a leakage-free split and a fetcher.

Example:
    >>> from kg.datasets import load_skillkg
    >>> data = load_skillkg(variant="split")  # doctest: +SKIP
    >>> data.stats()["splits"]["test"]  # doctest: +SKIP
    {'lines': 770, 'unique': 498}
"""

from kg.datasets.fetch import (
    COMMIT,
    DEFAULT_URL,
    ChecksumError,
    FetchError,
    default_cache_dir,
    default_data_dir,
    fetch_skillkg,
)
from kg.datasets.skillkg import (
    DATA_ENV,
    VARIANTS,
    SkillKGData,
    detect_layout,
    load_skillkg,
    resolve_data_root,
)
from kg.datasets.split import (
    CleanSplit,
    SplitFrames,
    load_named_split,
    make_clean_split,
    split_names,
    verify_manifest,
    write_split,
)

__all__ = [
    "COMMIT",
    "DATA_ENV",
    "DEFAULT_URL",
    "VARIANTS",
    "ChecksumError",
    "CleanSplit",
    "FetchError",
    "SkillKGData",
    "SplitFrames",
    "default_cache_dir",
    "default_data_dir",
    "detect_layout",
    "fetch_skillkg",
    "load_named_split",
    "load_skillkg",
    "make_clean_split",
    "resolve_data_root",
    "split_names",
    "verify_manifest",
    "write_split",
]
