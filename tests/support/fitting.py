"""The overfit tests' fit: a detector trained on a few fixed batches until it knows them."""

from __future__ import annotations

from typing import Any

import torch


def fit_batches(model: torch.nn.Module, batches: list[dict[str, Any]], steps: int,
                lr: float = 3e-3) -> tuple[dict[str, float], dict[str, float]]:
    """`steps` AdamW steps (no weight decay, gradient norm clipped at 10) on `batches` in turn, the model in
    train mode -> (the loss parts of the first step, those of the last)."""
    optimizer = torch.optim.AdamW(model.parameters(), lr=lr, weight_decay=0.0)
    model.train()
    first: dict[str, float] = {}
    parts: dict[str, float] = {}
    for step in range(steps):
        batch = batches[step % len(batches)]
        loss, parts = model.loss(model(batch), batch)
        first = first or parts
        optimizer.zero_grad()
        loss.backward()
        torch.nn.utils.clip_grad_norm_(model.parameters(), 10.0)
        optimizer.step()
    return first, parts
