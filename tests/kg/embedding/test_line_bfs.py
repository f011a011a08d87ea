import itertools
from fractions import Fraction

import pytest
import torch

from kg.embedding.line_bfs import (
    LineBFS,
    LineBFSConfig,
    bfs_contexts,
    fit_line_bfs,
    negative_sampler,
)

pytestmark = pytest.mark.usefixtures("one_thread")


def _pairs(edge_index, num_nodes, depth, **kw):
    src, dst, weight, hop = bfs_contexts(edge_index, num_nodes, depth, **kw)
    return {
        (int(s), int(d)): (int(h), Fraction(float(w)).limit_denominator(1000))
        for s, d, w, h in zip(src, dst, weight, hop, strict=True)
    }


def test_bfs_contexts_on_a_small_graph():
    # 0 - 1 - 2 - 3, and 1 - 4 (given in one direction; contexts ignore direction)
    edge_index = torch.tensor([[0, 1, 2, 1], [1, 2, 3, 4]])
    got = _pairs(edge_index, 5, depth=2)
    one = Fraction(1)
    expected = {
        (0, 1): (1, one), (1, 0): (1, one), (1, 2): (1, one), (2, 1): (1, one),
        (2, 3): (1, one), (3, 2): (1, one), (1, 4): (1, one), (4, 1): (1, one),
        # hop 2: d_i * P^2[i, j] / 2, damped by the degree of the node in between
        (0, 2): (2, Fraction(1, 6)), (0, 4): (2, Fraction(1, 6)),
        (2, 0): (2, Fraction(1, 6)), (2, 4): (2, Fraction(1, 6)),
        (4, 0): (2, Fraction(1, 6)), (4, 2): (2, Fraction(1, 6)),
        (1, 3): (2, Fraction(1, 4)), (3, 1): (2, Fraction(1, 4)),
    }  # fmt: skip
    assert got == expected
    assert _pairs(edge_index, 5, depth=1) == {k: v for k, v in expected.items() if v[0] == 1}


def test_bfs_contexts_weights_parallel_edges_and_direction():
    edge_index = torch.tensor([[0, 0, 1], [1, 1, 2]])
    got = _pairs(edge_index, 3, depth=1)
    assert got[(0, 1)] == (1, Fraction(2)) and got[(1, 2)] == (1, Fraction(1))
    directed = _pairs(edge_index, 3, depth=2, directed=True)
    assert set(directed) == {(0, 1), (1, 2), (0, 2)}
    with pytest.raises(ValueError, match="depth"):
        bfs_contexts(edge_index, 3, depth=0)


def test_negative_sampler_follows_degree_to_the_075():
    # degrees 1, 2, 4, 8 at nodes 1..4 (a star around node 0 with parallel edges)
    heads = torch.tensor([0] * 15)
    tails = torch.tensor([1] + [2] * 2 + [3] * 4 + [4] * 8)
    sampler = negative_sampler(torch.stack([heads, tails]), 6)
    draws = sampler.sample((200_000,), torch.Generator().manual_seed(0))
    freq = torch.bincount(draws, minlength=6).double() / draws.numel()
    degree = torch.tensor([15.0, 1, 2, 4, 8, 0], dtype=torch.float64)
    expected = degree.pow(0.75) / degree.pow(0.75).sum()
    assert freq[5] == 0  # isolated nodes are never drawn
    assert torch.allclose(freq, expected, atol=0.005)


def test_align_finds_a_planted_duplicate():
    gen = torch.Generator().manual_seed(3)
    edges = torch.randint(0, 40, (2, 160), generator=gen)
    edges = edges[:, edges[0] != edges[1]]
    twin = edges.clone()  # entity 40 gets every edge of entity 0
    touches = (twin == 0).any(0)
    twin = twin[:, touches]
    twin[twin == 0] = 40
    graph = torch.cat([edges, twin], 1)
    names = [f"e{i}" for i in range(41)]
    config = LineBFSConfig(dim=32, samples=400_000, batch_size=4096)
    model, stats = fit_line_bfs(graph, 41, config, seed=0, names=names)
    assert stats["samples"] >= 400_000 and stats["samples_per_s"] > 0
    pairs = model.align(threshold=10.0)
    with_twin = [p for p in pairs if "e40" in p[:2]]
    assert set(with_twin[0][:2]) == {"e0", "e40"}
    d = with_twin[0][2]
    assert all(a[2] <= b[2] for a, b in itertools.pairwise(pairs))
    assert next(p for p in model.align(threshold=d + 1e-6) if "e40" in p[:2])[:2] == ("e0", "e40")
    assert model.distance(torch.tensor([0]), torch.tensor([40]))[0] == pytest.approx(d, abs=1e-5)


def test_line_bfs_is_seeded_and_loss_is_finite():
    edges = torch.tensor([[0, 1, 2, 3, 4], [1, 2, 3, 4, 0]])
    config = LineBFSConfig(dim=8, samples=20_000, batch_size=1024, share=64)
    a, _ = fit_line_bfs(edges, 5, config, seed=1)
    b, _ = fit_line_bfs(edges, 5, config, seed=1)
    c, _ = fit_line_bfs(edges, 5, config, seed=2)
    assert torch.equal(a.embedding(), b.embedding())
    assert not torch.equal(a.embedding(), c.embedding())
    model = LineBFS(5, dim=8)
    loss = model.loss(torch.tensor([0, 1]), torch.tensor([1, 2]), torch.tensor([[3, 4]]))
    assert torch.isfinite(loss)
    with pytest.raises(ValueError, match="divide"):
        model.loss(torch.tensor([0, 1, 2]), torch.tensor([1, 2, 3]), torch.tensor([[3], [4]]))


def test_line_bfs_orders_and_bad_input():
    assert LineBFS(4, dim=6, order="first").embedding().shape == (4, 6)
    assert LineBFS(4, dim=6, order="second").embedding().shape == (4, 6)
    assert LineBFS(4, dim=6, order="both").embedding().shape == (4, 6)
    with pytest.raises(ValueError, match="order"):
        LineBFS(4, order="third")
    with pytest.raises(ValueError, match="at least one edge"):
        fit_line_bfs(torch.zeros(2, 0, dtype=torch.long), 3)
    with pytest.raises(ValueError, match="multiple of share"):
        fit_line_bfs(torch.tensor([[0], [1]]), 2, LineBFSConfig(batch_size=100, share=64))


@pytest.mark.parametrize("order", ["first", "second", "both"])
def test_analytic_gradient_equals_autograd(order):
    gen = torch.Generator().manual_seed(0)
    model = LineBFS(20, dim=12, order=order)
    with torch.no_grad():
        for param in model.parameters():
            param.normal_(generator=gen)
    src, dst = (
        torch.randint(0, 20, (64,), generator=gen),
        torch.randint(0, 20, (64,), generator=gen),
    )
    neg = torch.randint(0, 20, (8, 3), generator=gen)
    loss = model.loss(src, dst, neg)
    loss.backward()
    expected = [
        torch.zeros_like(p) if p.grad is None else p.grad.clone() for p in model.parameters()
    ]
    assert float(model.accumulate_grad(src, dst, neg)) == pytest.approx(float(loss.detach()))
    for param, grad in zip(model.parameters(), expected, strict=True):
        assert torch.allclose(param.grad, grad, atol=1e-6)
