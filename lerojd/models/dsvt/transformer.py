"""The DSVT backbone: stages of DSVT blocks on sparse pillars, with attention pooling between stages
(docs/dsvt.md, sections 1.3 - 1.5).

Each stage builds two partitions of its pillars (lerojd.models.dsvt.sets): partition 0 with windows of
`window_shape` and the stage's first shift, partition 1 with the hybrid windows `window_shape * hybrid_factor`
and the second shift. Block b uses partition b % 2; inside a block, one encoder layer attends within the
partition's Y_MAJOR sets and a second within its X_MAJOR sets, and a residual add & norm wraps the pair.
Every encoder layer has its own position embedding of the pillars' in-window positions in the partition it
attends in. (OpenPCDet's DSVT gives encoder layer i of every block the embedding of partition i's windows
while the block attends in partition b % 2, so the layer that gets the other partition's embedding is the
second in blocks 0 and 2 and the first in blocks 1 and 3, a mismatch its code marks as a known bug;
docs/dsvt.md, section 5.)
"""

from __future__ import annotations

from torch import Tensor, nn

from lerojd.models.dsvt.attention import AttentionPooling, EncoderLayer, PositionEmbedding, window_position
from lerojd.models.dsvt.config import DSVTConfig
from lerojd.models.dsvt.sets import X_MAJOR, Y_MAJOR, SetPartition, pooling_index, set_partition, window_partition


class DSVTBlock(nn.Module):
    """Two encoder layers (Y_MAJOR then X_MAJOR sets of one partition) and a residual add & norm."""

    def __init__(self, d_model: int, num_heads: int, dim_feedforward: int, dropout: float, activation: str):
        super().__init__()
        self.encoders = nn.ModuleList([EncoderLayer(d_model, num_heads, dim_feedforward, dropout, activation)
                                       for _ in (Y_MAJOR, X_MAJOR)])
        self.pos_embeddings = nn.ModuleList([PositionEmbedding(d_model) for _ in (Y_MAJOR, X_MAJOR)])
        self.norm = nn.LayerNorm(d_model)

    def forward(self, x: Tensor, positions: Tensor, sets: SetPartition) -> Tensor:
        """x (N, C); positions (N, 2) in-window positions of the partition `sets` -> (N, C)."""
        y = x
        for order in (Y_MAJOR, X_MAJOR):
            pos = self.pos_embeddings[order](positions).to(y.dtype)
            y = self.encoders[order](y, pos, sets, order)
        return self.norm(y + x)


class DSVT(nn.Module):
    """Sparse pillar features (N, d_model) with coords (N, 3) (sample, iy, ix) -> the last stage's features
    and coords."""

    def __init__(self, cfg: DSVTConfig):
        super().__init__()
        self.cfg = cfg
        self.stages = nn.ModuleList()
        self.pools = nn.ModuleList()
        for s in range(cfg.num_stages):
            self.stages.append(nn.ModuleList([
                DSVTBlock(cfg.d_model, cfg.num_heads[s], cfg.dim_feedforward[s], cfg.dropout, cfg.activation)
                for _ in range(cfg.num_blocks[s])]))
            if s + 1 < cfg.num_stages:
                sx, sy, _ = cfg.downsample_stride[s]
                self.pools.append(AttentionPooling(cfg.d_model, sx * sy, cfg.num_heads[s]))
        for p in self.parameters():  # DSVT's initialisation: Xavier-uniform for every matrix
            if p.dim() > 1:
                nn.init.xavier_uniform_(p)

    def windows(self, stage: int) -> tuple[tuple[int, int], tuple[int, int]]:
        """(wx, wy) of partition 0 and of the hybrid partition 1 of `stage`."""
        wx, wy, _ = self.cfg.window_shape[stage]
        hx, hy, _ = self.cfg.hybrid_factor
        return (wx, wy), (wx * hx, wy * hy)

    def partitions(self, coords: Tensor, stage: int) -> list[tuple[Tensor, SetPartition]]:
        """[(in-window positions (N, 2), SetPartition)] of partitions 0 and 1 of `stage` (no gradients)."""
        grid = self.cfg.stage_shapes[stage]
        out = []
        for window, shift in zip(self.windows(stage), self.cfg.shifts[stage], strict=True):
            win = window_partition(coords, grid, window, shift[:2])
            out.append((window_position(win.local, window, self.cfg.normalize_pos),
                        set_partition(win, window, self.cfg.set_size[stage])))
        return out

    def forward(self, features: Tensor, coords: Tensor) -> tuple[Tensor, Tensor]:
        x = features
        for s, blocks in enumerate(self.stages):
            parts = self.partitions(coords, s)
            for b, block in enumerate(blocks):
                positions, sets = parts[b % 2]
                x = block(x, positions, sets)
            if s + 1 < len(self.stages):
                sx, sy, _ = self.cfg.downsample_stride[s]
                pool = pooling_index(coords, self.cfg.stage_shapes[s], (sx, sy))
                x = self.pools[s](x, pool.target, pool.position, pool.coords.shape[0])
                coords = pool.coords
        return x, coords
