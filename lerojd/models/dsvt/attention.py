"""DSVT's layers: the learned position embedding, set attention, the encoder layer and the attention pooling
(docs/dsvt.md, sections 1.4 and 1.5).

Set attention is multi-head self-attention inside each set of a partition (lerojd.models.dsvt.sets), with
the position embedding added to queries and keys (not values) and padding slots masked as keys. The
projections are per token, so they run once per pillar before the pillars are gathered into sets, and the
output projection once per pillar after each pillar's non-padding slot is gathered back: the same result as
projecting every slot, without the repeated work. The attention itself is batched matmuls over the sets
(softmax in float32), faster on a CPU than `F.scaled_dot_product_attention` for sets this small
(docs/dsvt.md, section 4.2).
"""

from __future__ import annotations

import math

import torch
import torch.nn.functional as F
from torch import Tensor, nn

from lerojd.models.dsvt.sets import SetPartition


class PositionEmbedding(nn.Module):
    """Learned absolute embedding of a pillar's position in its window: Linear -> BatchNorm -> ReLU -> Linear.

    (N, 2) positions (x, y) in pillars, relative to the window centre -> (N, d_model).
    """

    def __init__(self, d_model: int):
        super().__init__()
        self.net = nn.Sequential(nn.Linear(2, d_model), nn.BatchNorm1d(d_model), nn.ReLU(), nn.Linear(d_model, d_model))

    def forward(self, position: Tensor) -> Tensor:
        return self.net(position)


def window_position(local: Tensor, window: tuple[int, int], normalize: bool) -> Tensor:
    """In-window (x, y) (N, 2) int64 -> float32 positions relative to the window centre (DSVT's
    `coors_in_win - win / 2`), optionally scaled to [-pi, pi)."""
    half = local.new_tensor(window, dtype=torch.float32) / 2
    pos = local.to(torch.float32) - half
    return pos / half * math.pi if normalize else pos


class SetAttention(nn.Module):
    """Multi-head attention inside the sets of one order of a partition."""

    def __init__(self, d_model: int, num_heads: int, dropout: float):
        super().__init__()
        self.num_heads, self.dropout = num_heads, dropout
        self.qk = nn.Linear(d_model, 2 * d_model)
        self.v = nn.Linear(d_model, d_model)
        self.out = nn.Linear(d_model, d_model)

    def forward(self, x: Tensor, pos: Tensor, indices: Tensor, padding: Tensor, slot_of_pillar: Tensor) -> Tensor:
        """x, pos (N, C); indices, padding (S, T) of one order; slot_of_pillar (N,) -> (N, C)."""
        n, c = x.shape
        s, t = indices.shape
        h = self.num_heads
        q, k = self.qk(x + pos).chunk(2, dim=-1)
        v = self.v(x)
        # (S, T, C) -> (S, h, T, C / h)
        q, k, v = (a[indices].view(s, t, h, c // h).transpose(1, 2) for a in (q, k, v))
        # written out rather than F.scaled_dot_product_attention: with sets this small, oneDNN's batched matmuls
        # beat the CPU flash kernel (whose bf16 backward was ~8x slower than fp32 here); softmax in float32
        scores = torch.matmul(q, k.transpose(-1, -2)).float() * (c // h) ** -0.5  # (S, h, T, T)
        scores = scores.masked_fill(padding[:, None, None, :], float("-inf"))  # padding keys: no attention
        weights = F.dropout(scores.softmax(dim=-1), self.dropout, self.training).to(v.dtype)
        y = torch.matmul(weights, v)
        y = y.transpose(1, 2).reshape(s * t, c)[slot_of_pillar]  # each pillar's non-padding slot
        return self.out(y)


class EncoderLayer(nn.Module):
    """DSVT's encoder layer: set attention -> add & norm -> feed-forward -> add & norm, then an outer
    residual add & norm around the whole (DSVT_EncoderLayer wrapping SetAttention)."""

    def __init__(self, d_model: int, num_heads: int, dim_feedforward: int, dropout: float, activation: str):
        super().__init__()
        self.attn = SetAttention(d_model, num_heads, dropout)
        self.norm1, self.norm2, self.norm_out = nn.LayerNorm(d_model), nn.LayerNorm(d_model), nn.LayerNorm(d_model)
        self.ff = nn.Sequential(nn.Linear(d_model, dim_feedforward), nn.GELU() if activation == "gelu" else nn.ReLU(),
                                nn.Linear(dim_feedforward, d_model))

    def forward(self, x: Tensor, pos: Tensor, sets: SetPartition, order: int) -> Tensor:
        y = self.norm1(x + self.attn(x, pos, sets.indices[order], sets.padding[order], sets.slot_of_pillar[order]))
        y = self.norm2(y + self.ff(y))
        return self.norm_out(y + x)


class AttentionPooling(nn.Module):
    """DSVT's attention-style downsampling of sx * sy fine pillars into one coarse pillar.

    The query is the max over the coarse pillar's cells (empty cells hold zeros, as in DSVT), the keys are
    the cells' features plus a learned per-cell embedding, the values the cells' features; the output is
    LayerNorm(attention + query).
    """

    def __init__(self, d_model: int, pool_volume: int, num_heads: int):
        super().__init__()
        self.attn = nn.MultiheadAttention(d_model, num_heads, batch_first=True)
        self.cell_embedding = nn.Parameter(torch.empty(pool_volume, d_model))
        nn.init.normal_(self.cell_embedding, std=0.01)
        self.norm = nn.LayerNorm(d_model)

    def forward(self, x: Tensor, target: Tensor, position: Tensor, num_coarse: int) -> Tensor:
        """x (N, C) fine features; target, position (N,) -> (num_coarse, C)."""
        cells = x.new_zeros((num_coarse, self.cell_embedding.shape[0], x.shape[1]))
        cells = cells.index_put((target, position), x)
        query = cells.max(dim=1, keepdim=True).values
        out = self.attn(query, cells + self.cell_embedding.to(cells.dtype), cells, need_weights=False)[0]
        return self.norm(out + query).squeeze(1)
