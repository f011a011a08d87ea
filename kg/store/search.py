"""Breadth-first search shared by the backends that search the graph client-side."""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence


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


#: The sorted, distinct neighbours of each of a list of entities (one round trip per level).
AdjacentMany = Callable[[Sequence[str]], Mapping[str, Sequence[str]]]


def level_hops(start: str, k: int, adjacent_many: AdjacentMany) -> dict[str, int]:
    """:func:`bfs_hops` for backends that answer a whole level in one query."""
    hops = {start: 0}
    frontier = [start]
    for depth in range(1, k + 1):
        adjacent = adjacent_many(frontier)
        following = [n for node in frontier for n in adjacent.get(node, ()) if n not in hops]
        frontier = list(dict.fromkeys(following))
        hops |= dict.fromkeys(frontier, depth)
        if not frontier:
            break
    return hops


def level_shortest_path(source: str, target: str, adjacent_many: AdjacentMany) -> list[str] | None:
    """The lexicographically smallest shortest path, by breadth-first search a level at a time.

    Each level is expanded in the embedded store's order (frontier in path order, each node's
    neighbours sorted by name), so the first path found is the one the embedded store gives.
    """
    if source == target:
        return [source]
    parent: dict[str, str | None] = {source: None}
    frontier = [source]
    while frontier:
        adjacent = adjacent_many(frontier)
        following = []
        for node in frontier:
            for neighbour in adjacent.get(node, ()):
                if neighbour in parent:
                    continue
                parent[neighbour] = node
                if neighbour == target:
                    return unwind_path(parent, target)
                following.append(neighbour)
        frontier = following
    return None
