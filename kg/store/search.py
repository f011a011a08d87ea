"""Breadth-first search shared by the backends that search the graph client-side."""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping


def bfs_hops(start: str, k: int, adjacent: Callable[[str], Iterable[str]]) -> dict[str, int]:
    """Hop distance of every entity within ``k`` hops of ``start`` (``start`` at 0).

    Args:
        start: The center entity.
        k: The largest hop distance.
        adjacent: The neighbours of an entity (in the direction being followed).
    """
    hops = {start: 0}
    frontier = [start]
    for depth in range(1, k + 1):
        following = []
        for node in frontier:
            for neighbour in adjacent(node):
                if neighbour not in hops:
                    hops[neighbour] = depth
                    following.append(neighbour)
        frontier = following
        if not frontier:
            break
    return hops


def unwind_path(parent: Mapping[str, str | None], target: str) -> list[str]:
    """The path from the search's root to ``target`` through the ``parent`` links."""
    path = [target]
    while parent[path[-1]] is not None:
        path.append(parent[path[-1]])  # type: ignore[arg-type]
    return path[::-1]
