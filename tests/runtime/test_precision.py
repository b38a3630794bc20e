"""Mixed precision: the choice `auto` makes, the detector's dtypes under bf16, and bf16 / fp32 trainings that
learn, are deterministic in each precision and record what they ran with."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch

from lerojd.errors import ConfigError
from lerojd.models import build_detector, collate, load_model_config
from lerojd.models import load_model_config as load_cfg
from lerojd.runtime import precision as prec
from lerojd.runtime.threads import one_torch_thread
from lerojd.training.config import TrainConfig, load_train_config
from lerojd.training.engine import RunSpec, train
from tests.support.learnable import write_configs, write_learnable_vod

REPO = Path(__file__).resolve().parents[2]


def test_auto_picks_bf16_only_where_the_cpu_has_bf16_units(monkeypatch):
    cpu = torch.device("cpu")
    monkeypatch.setattr(prec, "cpu_flags", lambda: frozenset({"avx2", "fma"}))
    assert prec.resolve_precision("auto", cpu) == "fp32"
    for flag in prec.CPU_BF16_FLAGS:
        monkeypatch.setattr(prec, "cpu_flags", lambda flag=flag: frozenset({"avx2", flag}))
        assert prec.resolve_precision("auto", cpu) == ("bf16" if torch.backends.mkldnn.is_available() else "fp32")
    # an explicit choice is kept whatever the hardware
    monkeypatch.setattr(prec, "cpu_flags", lambda: frozenset())
    assert prec.resolve_precision("bf16", cpu) == "bf16" and prec.resolve_precision("fp32", cpu) == "fp32"


def test_unknown_precision_is_a_config_error_naming_the_key(tmp_path):
    with pytest.raises(ConfigError, match="precision"):
        prec.resolve_precision("fp16", torch.device("cpu"))
    path = tmp_path / "train.yaml"
    path.write_text("precision: half\n")
    with pytest.raises(ConfigError, match=r"train.yaml.*precision.*'half'"):
        load_train_config(path)


def test_shipped_train_configs_choose_auto():
    for scale in ("small", "paper"):
        assert load_train_config(REPO / f"config/train/{scale}.yaml").precision == "auto"


def test_bf16_forward_gives_float32_head_maps_close_to_fp32(one_torch_thread):
    cfg = load_model_config(REPO / "config/models/pointpillars.yaml", "small")
    torch.manual_seed(0)
    model = build_detector(cfg).eval()
    gen = torch.Generator().manual_seed(1)
    pts = torch.zeros(3000, 9)
    pts[:, 0] = torch.rand(3000, generator=gen) * 50
    pts[:, 1] = torch.rand(3000, generator=gen) * 40 - 20
    pts[:, 2] = torch.rand(3000, generator=gen) * 2 - 1
    batch = collate([{"points": pts.numpy(), "gt_boxes": torch.zeros(0, 7).numpy(),
                      "gt_labels": torch.zeros(0, dtype=torch.long).numpy(), "frame": "00000"}])
    with torch.no_grad():
        ref = model(batch)
        model.precision = "bf16"
        out = model(batch)
    for key in ("cls", "box", "dir"):
        assert out[key].dtype == torch.float32 and out[key].is_contiguous()
        # bf16 keeps 8 significant bits: the maps agree to a few per cent of their spread
        assert (out[key] - ref[key]).abs().max() < 0.05 * ref[key].std() + 0.05
    assert out["bev_features"].dtype == torch.bfloat16 and ref["bev_features"].dtype == torch.float32


@pytest.fixture(scope="module")
def learnable(tmp_path_factory):
    root = tmp_path_factory.mktemp("precision")
    vod = write_learnable_vod(root / "vod")
    model_yaml, train_yaml = write_configs(root)
    return {"root": root, "vod": vod, "model_yaml": model_yaml, "train_yaml": train_yaml}


def run(learnable, out: Path, precision: str) -> dict:
    vod = learnable["vod"]
    base = load_train_config(learnable["train_yaml"])
    cfg = TrainConfig.from_dict({**base.to_dict(), "precision": precision})
    spec = RunSpec(data_root=vod["root"], split_dir=vod["split_dir"], base=vod["base"], modality="RL",
                   model_config=load_cfg(learnable["model_yaml"], "learnable"), train_config=cfg,
                   weights_out=out / "weights.pt", metrics_out=out / "metrics.json", log=out / "train.log",
                   checkpoint_dir=out / "ckpt", progress=False, seed=0, device="cpu")
    with one_torch_thread():
        return train(spec)


@pytest.mark.slow
@pytest.mark.parametrize("precision", ["fp32", "bf16"])
def test_each_precision_learns_is_deterministic_and_is_recorded(learnable, tmp_path, precision):
    first = run(learnable, tmp_path / "a", precision)
    second = run(learnable, tmp_path / "b", precision)
    assert first["precision"] == precision and first["device"] == "cpu"
    assert first["val"]["entire"]["mAP"]["3d"] > 30 and first["test"]["entire"]["mAP"]["3d"] > 15
    drop = ("wall_time_s",)
    assert {k: v for k, v in first.items() if k not in drop} == {k: v for k, v in second.items() if k not in drop}
