"""Download the published SkillKG files into a local cache, checked file by file.

The files come from the original repository (``tsingmr/SkillKG`` on GitHub, pinned to one
commit) and are laid out like the project's shared copy::

    <dest>/split/{entities.dict,relations.dict,train.txt,valid.txt,test.txt}
    <dest>/SkillKG-meta/{gt2id.txt,entity2text.txt,entity2textlong.txt,...}
    <dest>/SkillKG/{gt2id.txt,entity2text.txt,entity2textlong.txt,...}

Every file is checked against the SHA-256 in :data:`FILES`. Downloads go to a staging folder
inside ``dest`` and are moved into place only once every file has passed its check, so a
failed fetch (network error, checksum mismatch) leaves nothing behind.

Example:
    >>> root = fetch_skillkg()  # doctest: +SKIP
    >>> sorted(p.name for p in root.iterdir())  # doctest: +SKIP
    ['SkillKG', 'SkillKG-meta', 'split']
"""

from __future__ import annotations

import hashlib
import os
import shutil
import tempfile
import urllib.error
import urllib.request
from dataclasses import dataclass
from pathlib import Path

from tqdm.auto import tqdm

from kg.cache import cache_root
from kg.errors import KGError

#: The commit of ``tsingmr/SkillKG`` whose files the checksums below describe.
COMMIT = "e2df0edf1f6482efc82f3432741ce108646a8ad8"
#: Base URL of the raw files at :data:`COMMIT`; a file's URL is ``<base>/<remote path>``.
DEFAULT_URL = f"https://raw.githubusercontent.com/tsingmr/SkillKG/{COMMIT}"
#: Environment variable naming the cache folder (default ``~/.cache/skillkg-gym``).
_CHUNK = 1 << 16  # bytes read per network call
_TIMEOUT_S = 60.0  # seconds before a stalled download fails


class FetchError(KGError):
    """A download that failed (network error, missing remote file or bad checksum)."""


class ChecksumError(FetchError):
    """A downloaded file whose size or SHA-256 differs from the published one."""


@dataclass(frozen=True)
class RemoteFile:
    """One published data file.

    Attributes:
        local: Path inside the local data root, e.g. ``split/train.txt``.
        remote: Path inside the repository, e.g. ``Embedding/data/skillkg/train.txt``.
        sha256: Hex SHA-256 of the file's bytes.
        size: Size in bytes.
    """

    local: str
    remote: str
    sha256: str
    size: int


def _files(local_dir: str, remote_dir: str, table: str) -> tuple[RemoteFile, ...]:
    rows = (line.split() for line in table.strip().splitlines())
    return tuple(
        RemoteFile(f"{local_dir}/{name}", f"{remote_dir}/{name}", digest, int(size))
        for name, size, digest in rows
    )


#: Every file the loaders and the fetch cache know, with size and SHA-256 (computed from the
#: files at :data:`COMMIT`).
FILES: tuple[RemoteFile, ...] = (
    _files(
        "split",
        "Embedding/data/skillkg",
        """
        entities.dict 17780 5f250fa27627403785751eba4b54bed7261b798a56a332ef44f52b8650ed8470
        relations.dict 155 76e5efa359c05d0eb298ebe75c17d8314221452e4f014072f5760f0e3dfa0d1b
        train.txt 247958 dbcd785e46562580dc48919c1ddafd98459b065961c1d4acb61171328e851f0e
        valid.txt 20451 fc63efe3adcc72b4834eac5967f4cc726aa7c644eb4bf34401e1941ccb2b9da8
        test.txt 20621 0cdf1ffcb065f86944039db3646ea3db965e7315df92735f779d64fca3f861ff
        """,
    )
    + _files(
        "SkillKG-meta",
        "SkillKG/SkillKG-meta",
        """
        data_info.txt 45158 225139512c53f385bfd58f71a45f0f463af065cf208e2df707b35530913e2a7a
        entities.txt 14210 4155cab0fa38d02d459d04611950fe5f055f61ac80fda5f70a7eb71c8f8353e7
        entity2text.txt 59015 5296ff0223753d0b56025b6c04db608454afc470329d7f49a475f97098096def
        entity2textlong.txt 640614 6833e4f76f6805661d47487d9e3d81a1421ff2fcea5b771f8c897c04ff907f5e
        gt2id.txt 208517 9ed2a1a70de77e7bda30b4ef409a42d29d374b3ded2c47e6b5744c2b99ba4df6
        relation2text.txt 226 4b62e6d4ab838258d4a8605cb93669aa075d60dcfa82ec4e60121128043ac873
        relations.txt 113 228e76420a118ea6ce9081c4329d8fb407db3bbb88faf8a28df28d66635ac517
        """,
    )
    + _files(
        "SkillKG",
        "SkillKG/SkillKG",
        """
        data_info.txt 44690 1f1711bc91b41a0e216d6ff2563949d49098353bd9f758eb8e6b25b4b14a0f91
        entities.txt 13915 7e64164f85c5f0dbb0b70680a28d91d6feb14847a47ae3968d3e3b5c9e6c1639
        entity2text.txt 58252 a77184685967aea7dad23b0b5364964131fb7b3c6ecc62bc94842d7e3bfaaf77
        entity2textlong.txt 635094 10a169d81f4530bdbc4831a013faa56d55d4b1469a42d62e51b275c4096f8f0b
        gt2id.txt 169070 6f6bff90549f9efd7deca0fd1f6bfd71aa125bbd7e9637fc885d87f741e6b1d4
        relation2text.txt 204 d9a4f80a66155bbae254e9ff09bcb65f8d8694e266aa410e14d89cb2d8d0a6c3
        relations.txt 102 a697376d34b273947a75fe7e358fea8ed9000177a1884addfe088ac4562d999d
        """,
    )
)


def default_cache_dir() -> Path:
    """Return the project's cache folder: ``$SKILLKG_CACHE`` or ``~/.cache/skillkg-gym``."""
    return cache_root()


def default_data_dir() -> Path:
    """Return where :func:`fetch_skillkg` puts the data by default (``<cache>/data/skillkg``)."""
    return default_cache_dir() / "data" / "skillkg"


def sha256_file(path: Path) -> str:
    """Return the hex SHA-256 of a file's bytes."""
    digest = hashlib.sha256()
    with path.open("rb") as stream:
        for chunk in iter(lambda: stream.read(_CHUNK), b""):
            digest.update(chunk)
    return digest.hexdigest()


def is_valid(path: Path, file: RemoteFile) -> bool:
    """Whether ``path`` exists and has the published size and SHA-256 of ``file``."""
    return path.is_file() and path.stat().st_size == file.size and sha256_file(path) == file.sha256


def is_complete(root: Path) -> bool:
    """Whether ``root`` holds every file of :data:`FILES` (checked by size only, for speed)."""
    return all(
        (root / f.local).is_file() and (root / f.local).stat().st_size == f.size for f in FILES
    )


def fetch_skillkg(
    dest: Path | None = None,
    base_url: str = DEFAULT_URL,
    force: bool = False,
    progress: bool = True,
) -> Path:
    """Download the SkillKG data files and check each against its published SHA-256.

    Files already present with the right checksum are kept unless ``force`` is set.

    Args:
        dest: Data root to fill; :func:`default_data_dir` when omitted.
        base_url: Where the repository's files live (``https://``, ``http://`` or ``file://``);
            a file's URL is ``<base_url>/<path in the repository>``.
        force: Download every file again even if a valid copy is present.
        progress: Show a progress bar (on standard error).

    Returns:
        The data root, holding ``split/``, ``SkillKG-meta/`` and ``SkillKG/``.

    Raises:
        FetchError: If a file cannot be downloaded (the message names the URL).
        ChecksumError: If a downloaded file differs from the published one.
            In both cases nothing new is left in ``dest``.
    """
    root = Path(dest).expanduser() if dest is not None else default_data_dir()
    wanted = [f for f in FILES if force or not is_valid(root / f.local, f)]
    if not wanted:
        return root
    created = not root.exists()
    root.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=".fetch-", dir=root))
    try:
        with tqdm(
            total=sum(f.size for f in wanted),
            unit="B",
            unit_scale=True,
            desc="SkillKG",
            disable=not progress,
        ) as bar:
            for file in wanted:
                _download(f"{base_url.rstrip('/')}/{file.remote}", staging / file.local, file, bar)
        for file in wanted:
            target = root / file.local
            target.parent.mkdir(parents=True, exist_ok=True)
            os.replace(staging / file.local, target)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        if created:
            shutil.rmtree(root, ignore_errors=True)
        raise
    shutil.rmtree(staging, ignore_errors=True)
    return root


def _download(url: str, path: Path, file: RemoteFile, bar: tqdm) -> None:
    """Stream ``url`` to ``path``, checking size and SHA-256 on the way."""
    path.parent.mkdir(parents=True, exist_ok=True)
    digest = hashlib.sha256()
    size = 0
    try:
        with urllib.request.urlopen(url, timeout=_TIMEOUT_S) as response, path.open("wb") as out:
            for chunk in iter(lambda: response.read(_CHUNK), b""):
                out.write(chunk)
                digest.update(chunk)
                size += len(chunk)
                bar.update(len(chunk))
    except (urllib.error.URLError, OSError, ValueError) as error:
        reason = getattr(error, "reason", error)
        raise FetchError(
            f"could not download {url}: {reason}; check the network connection, or pass "
            "--url with a mirror of the repository (or --data with a local copy)"
        ) from error
    if size != file.size or digest.hexdigest() != file.sha256:
        raise ChecksumError(
            f"{url}: checksum mismatch for {file.local}: got {size} bytes with SHA-256 "
            f"{digest.hexdigest()}, expected {file.size} bytes with SHA-256 {file.sha256}; "
            f"the source is not tsingmr/SkillKG at commit {COMMIT[:12]}"
        )
