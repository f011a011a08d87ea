import pytest
import torch
import torch.nn.functional as F  # noqa: N812 - the PyTorch convention
from torch_geometric.nn import RGCNConv

from agents.kge import RGCN, BasisRGCNConv, DistMult, TransE, pairwise_distance

pytestmark = pytest.mark.usefixtures("one_thread")

N, R = 30, 3


def _models(toy):
    return {
        "transe-l2": TransE(N, R, 16, p_norm=2.0),
        "transe-l1": TransE(N, R, 16, p_norm=1.0),
        "transe-direct": TransE(N, R, 16, inverse_relations=False),
        "transe-normalized": TransE(N, R, 16, normalize=True),
        "distmult": DistMult(N, R, 16),
        "distmult-symmetric": DistMult(N, R, 16, inverse_relations=False),
        "rgcn": RGCN(N, R, toy[:, [0, 2]].T, toy[:, 1], hidden_channels=16),
    }


KEYS = ["transe-l2", "transe-l1", "transe-direct", "transe-normalized", "distmult",
        "distmult-symmetric", "rgcn"]  # fmt: skip


@pytest.mark.parametrize("key", KEYS)
def test_score_shapes_and_finite_loss(key, toy):
    model = _models(toy)[key]
    h, r, t = toy[:7].unbind(1)
    tails, heads = model.score_tails(h, r), model.score_heads(r, t)
    assert tails.shape == (7, N) and heads.shape == (7, N)
    assert model(h, r, t).shape == (7,)
    loss = F.cross_entropy(tails, t) + F.cross_entropy(heads, h)
    assert torch.isfinite(loss)
    loss.backward()
    if not isinstance(model, RGCN):
        assert torch.isfinite(model.loss(h, r, t))  # PyG's margin ranking over negatives


def test_forward_agrees_with_score_tails(toy):
    for key, model in _models(toy).items():
        model.eval()
        h, r, t = toy[:5].unbind(1)
        all_tails = model.score_tails(h, r)
        torch.testing.assert_close(model(h, r, t), all_tails[torch.arange(5), t], msg=key,
                                   atol=1e-4, rtol=1e-4)  # fmt: skip


def test_fast_l2_matches_naive_broadcast():
    gen = torch.Generator().manual_seed(0)
    q, e = torch.randn(64, 50, generator=gen), torch.randn(300, 50, generator=gen)
    naive = (q[:, None, :] - e[None, :, :]).norm(dim=-1)
    assert torch.allclose(pairwise_distance(q, e, 2.0), naive, atol=1e-4)
    naive_l1 = (q[:, None, :] - e[None, :, :]).abs().sum(-1)
    assert torch.allclose(pairwise_distance(q, e, 1.0), naive_l1, atol=1e-4)


def test_transe_scores_match_naive_form_both_sides():
    model = TransE(N, R, 24, inverse_relations=False)
    h, r, t = torch.arange(6), torch.tensor([0, 1, 2, 0, 1, 2]), torch.arange(6, 12)
    ent, rel = model.node_emb.weight, model.rel_emb(r)
    tails = -(ent[h][:, None] + rel[:, None] - ent[None]).norm(dim=-1)
    heads = -(ent[None] + rel[:, None] - ent[t][:, None]).norm(dim=-1)
    assert torch.allclose(model.score_tails(h, r), tails, atol=1e-4)
    assert torch.allclose(model.score_heads(r, t), heads, atol=1e-4)


def test_inverse_relations_use_their_own_rows():
    model = TransE(N, R, 8)
    assert model.rel_emb.num_embeddings == 2 * R
    r, t = torch.tensor([1]), torch.tensor([4])
    assert torch.equal(model.score_heads(r, t), model.score_tails(t, r + R))


def test_basis_rgcn_conv_equals_pyg(toy):
    conv = BasisRGCNConv(16, 12, 2 * R, num_bases=3)
    x = torch.randn(N, 16, generator=torch.Generator().manual_seed(1))
    edge_index = torch.cat([toy[:, [0, 2]].T, toy[:, [2, 0]].T], 1)
    edge_type = torch.cat([toy[:, 1], toy[:, 1] + R])
    expected = RGCNConv.forward(conv, x, edge_index, edge_type)
    assert torch.allclose(conv(x, edge_index, edge_type), expected, atol=1e-5)


def test_rgcn_cache_follows_parameters(toy):
    model = RGCN(N, R, toy[:, [0, 2]].T, toy[:, 1], hidden_channels=8).eval()
    before = model.score_tails(toy[:3, 0], toy[:3, 1])
    other = RGCN(N, R, toy[:, [0, 2]].T, toy[:, 1], hidden_channels=8)
    model.load_state_dict(other.state_dict())
    after = model.score_tails(toy[:3, 0], toy[:3, 1])
    assert not torch.allclose(before, after)
    assert torch.allclose(after, other.eval().score_tails(toy[:3, 0], toy[:3, 1]))


def test_init_entities_rescales_and_checks_shape():
    model = TransE(N, R, 8)
    model.init_entities(torch.ones(N, 8), scale=2.0)
    assert torch.allclose(model.node_emb.weight.norm(dim=-1), torch.full((N,), 2.0))
    with pytest.raises(ValueError, match="shape"):
        model.init_entities(torch.ones(N, 9))
