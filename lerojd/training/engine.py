"""The training engine: one stage of an MSTM chain, an SSTM, or a teacher (paper Sec. 4.1 "Training").

One call of `train(spec)`:
1. resolve the run (train + model config, modality, stage) and its digest; seed every RNG;
2. build the train / val / test datasets (lerojd.data.dataset) and the detector (lerojd.models);
3. initialise: `--init` weights (the MSTM chain, KD students), optionally the release's continuation of
   the previous stage's optimiser and one-cycle schedule (`continue_schedule`); or resume this run from
   `checkpoint_dir/last.pt` when an earlier, killed run of the same command left one;
4. epochs: Adam (decoupled weight decay) under the adapted one-cycle schedule, gradient clipping,
   x-flip + scaling augmentation; after each epoch (from the `val_from` share of the epochs on) predict
   val, evaluate, keep the best epoch's weights (`best.pt`), write `last.pt`; stop early after `patience`
   epochs without a better selection metric (val mAP of `select_region` / `select_kind`), though not
   before `min_epochs` (a model still in its warm-up often scores 0 for a few epochs, which would otherwise
   end the run at once) nor before the first validated epoch;
5. evaluate the selected (best) weights on test; write the weights, the metrics JSON and the log; with
   `handoff`, also the test prediction files and their evaluation for `lerojd predict` / `lerojd evaluate`
   to take over (lerojd.training.handoff).

Resumability: the loader order and every augmentation draw are pure functions of (seed, epoch, index)
(lerojd.data.dataset), and `last.pt` holds the model, optimiser, step, RNG states and trainer history at an
epoch boundary, so a killed run restarted with the same command ends with the same weights and metrics
(all but the wall time) as an uninterrupted one.
"""

from __future__ import annotations

import contextlib
import logging
import math
import os
import sys
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import torch
from tqdm import tqdm

from lerojd.config import digest
from lerojd.data.dataset import DetectionDataset, epoch_batches
from lerojd.data.predictions import write_prediction_folder
from lerojd.data.vod import Labels, VodLayout, read_frame_ids
from lerojd.errors import ConfigError, LerojdError
from lerojd.evaluation.folder import DEFAULT_REGIONS, Region, evaluate, evaluate_folder
from lerojd.io import file_digest, write_json, write_text
from lerojd.kd import KDSpec, build_distiller, collate_with_teacher, teacher_assembler
from lerojd.models import batch_to, build_detector
from lerojd.models.registry import DetectorConfig
from lerojd.runtime import devices, runlock
from lerojd.runtime.precision import resolve_precision
from lerojd.training import checkpoint, handoff
from lerojd.training.config import TrainConfig
from lerojd.training.ema import WeightAverage
from lerojd.training.inference import (
    choose_device,
    collate_model_inputs,
    evaluate_split,
    frame_assembler,
    ground_truth,
    predict_labels,
)
from lerojd.training.schedule import one_cycle


@dataclass(frozen=True)
class RunSpec:
    """What one training reads and writes (the arguments of `lerojd train`)."""

    data_root: Path  # VoD root (real or generated mini-VoD)
    split_dir: Path  # holds train.txt, val.txt, test.txt
    modality: str  # "L", "RL" or "R"
    model_config: DetectorConfig  # resolved detector config (one scale)
    train_config: TrainConfig  # resolved training config
    weights_out: Path  # final weights: the best epoch's checkpoint
    metrics_out: Path  # metrics JSON
    log: Path  # training log (appended to on resume)
    checkpoint_dir: Path  # last.pt / best.pt of this run, beside the declared outputs
    stage: str = "first"  # "first" (a first stage or an SSTM) or "refine" (an MSTM refinement stage)
    base: Path | None = None  # base lidar index set (base.npz); required for L / RL
    thin: Path | None = None  # thinned index set (into the base rows); None = fraction 1
    init: Path | None = None  # weights of another run to start from
    continue_schedule: bool = False  # also take over init's optimiser state and one-cycle position
    seed: int = 0  # seeds the weights' initialisation, loader order and augmentation
    progress: bool = True  # tqdm bar per epoch on stderr
    keep_checkpoints: bool = False  # keep checkpoint_dir's files after a successful run
    device: str | None = None  # "cpu", "cuda", ...; None: CUDA when available
    kd: KDSpec | None = None  # distil from a frozen teacher (a KD student, lerojd.kd); None: no KD
    # The evaluation of val (epoch selection) and test: the same regions and recall points as `lerojd evaluate`.
    regions: dict[str, Region] = field(default_factory=lambda: dict(DEFAULT_REGIONS))  # name -> camera-frame region
    recall_points: int = 11  # 11 (VoD) or 40
    regions_file: Path | None = None  # the file `regions` was read from (None: the defaults), for the hand-over key
    # folder of the test predictions and metrics handed over (lerojd.training.handoff); None: none
    handoff: Path | None = None


def resolved_config(spec: RunSpec) -> dict:
    """Everything that fixes the result besides the seed and the input files (hashed as config_digest)."""
    out = {"train": spec.train_config.to_dict(), "model": spec.model_config.to_dict(),
           "modality": spec.modality, "stage": spec.stage, "continue_schedule": spec.continue_schedule}
    if spec.kd is not None:  # only then: the digests of runs without KD stay as they were
        out["kd"] = spec.kd.resolved()
    if spec.regions != DEFAULT_REGIONS or spec.recall_points != 11:  # likewise for the default evaluation
        out["evaluation"] = evaluation_config(spec)
    return out


def evaluation_config(spec: RunSpec) -> dict:
    """The val / test evaluation settings as JSON-able data (recorded in the metrics JSON)."""
    regions = {name: {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(region).items()}
               for name, region in spec.regions.items()}
    return {"regions": regions, "recall_points": spec.recall_points}


class _TqdmHandler(logging.Handler):
    """Log lines on stderr that do not break a running progress bar."""

    def emit(self, record: logging.LogRecord) -> None:
        tqdm.write(self.format(record), file=sys.stderr)


def make_logger(path: Path, echo: bool) -> logging.Logger:
    """A logger appending to `path` (a resumed run continues the same log), echoed on stderr if `echo`."""
    path.parent.mkdir(parents=True, exist_ok=True)
    logger = logging.getLogger(f"lerojd.training.engine.{path.resolve()}")
    logger.handlers.clear()
    logger.setLevel(logging.INFO)
    logger.propagate = False
    handlers: list[logging.Handler] = [logging.FileHandler(path, mode="a")]
    if echo:
        handlers.append(_TqdmHandler())
    for handler in handlers:
        handler.setFormatter(logging.Formatter("%(asctime)s %(message)s", "%Y-%m-%d %H:%M:%S"))
        logger.addHandler(handler)
    return logger


def log_history_path(spec: RunSpec) -> Path:
    return Path(spec.checkpoint_dir) / "train.log"


def keep_log_history(spec: RunSpec, log: logging.Logger) -> None:
    """The log of every process that worked on this run, in `spec.log`, also across a resume.

    Snakemake deletes a job's declared log before it runs, so a resumed run would lose its earlier epochs'
    lines: the checkpoint folder keeps a copy of the whole log (removed with the checkpoints), copied back
    into `spec.log` here and appended to alongside it.
    """
    history, declared = log_history_path(spec), Path(spec.log)
    if history.is_file() and history.resolve() != declared.resolve():
        for handler in log.handlers:
            handler.flush()
        with open(declared, "w") as out:
            out.write(history.read_text())  # the history holds every line the declared log ever had
    history.parent.mkdir(parents=True, exist_ok=True)
    handler = logging.FileHandler(history, mode="a")
    handler.setFormatter(logging.Formatter("%(asctime)s %(message)s", "%Y-%m-%d %H:%M:%S"))
    log.addHandler(handler)


def restore_log(spec: RunSpec, log: logging.Logger) -> None:
    """Write the whole history into `spec.log` again as the run ends: another Snakemake that planned this job
    too (after the lock wipe, README "When something goes wrong") deletes the declared log as it prepares its
    own job, before lerojd.runtime.runlock refuses it; the lines this process wrote went to the deleted file."""
    history, declared = log_history_path(spec), Path(spec.log)
    if history.is_file() and history.resolve() != declared.resolve():
        for handler in log.handlers:
            handler.flush()
        write_text(declared, history.read_text())


def build_datasets(spec: RunSpec) -> dict[str, DetectionDataset]:
    """Train (augmented, GT cropped to the range), val and test datasets of the run's modality."""
    cfg = spec.train_config
    assembler = frame_assembler(spec.data_root, spec.modality, spec.base, spec.thin, cfg.data)
    teacher = teacher_assembler(spec.kd, assembler.layout, cfg.data, spec.base)  # the KD teacher's cloud, or None
    out = {}
    for split in ("train", "val", "test"):
        frames = read_frame_ids(Path(spec.split_dir) / f"{split}.txt")
        if not frames:
            raise LerojdError(f"{Path(spec.split_dir) / f'{split}.txt'}: the {split} split is empty")
        training = split == "train"
        out[split] = DetectionDataset(assembler, frames, augment_config=cfg.augment if training else None,
                                      seed=spec.seed, point_range=spec.model_config.point_cloud_range,
                                      training=training, cache=cfg.cache_frames,
                                      teacher=teacher if training else None)
    return out


def make_loader(dataset: DetectionDataset, batches: list, num_workers: int):
    collate_fn = collate_model_inputs if dataset.teacher is None else collate_with_teacher
    return torch.utils.data.DataLoader(dataset, batch_sampler=batches, collate_fn=collate_fn,
                                       num_workers=num_workers)


def make_optimizer(model: torch.nn.Module, cfg: TrainConfig) -> torch.optim.Optimizer:
    """AdamW with decoupled weight decay (OpenPCDet's adam_onecycle), at the schedule's first LR and beta1.

    The fused implementation (one kernel over all parameters, on CPU and CUDA) replaces ~80 small tensor ops
    per parameter group and step; its update rule is AdamW's.
    """
    return torch.optim.AdamW(model.parameters(), lr=cfg.schedule.lr / cfg.schedule.div_factor,
                             betas=(cfg.schedule.moms[0], cfg.beta2), weight_decay=cfg.weight_decay, fused=True)


def set_hyperparameters(optimizer: torch.optim.Optimizer, lr: float, beta1: float, beta2: float) -> None:
    for group in optimizer.param_groups:
        group["lr"] = lr
        group["betas"] = (beta1, beta2)


def train_epoch(model, loader, optimizer, spec: RunSpec, step: int, total_steps: int, device, epoch: int,
                max_epochs: int, distiller=None, ema: WeightAverage | None = None) -> tuple[int, float]:
    """One pass over the training batches; returns (optimiser steps taken so far, mean loss).

    With a `distiller` (lerojd.kd.Distiller) the step loss is its KD objective, and its parameters (the
    feature adapter) are clipped together with the model's. An `ema` follows every optimiser step."""
    cfg = spec.train_config
    model.train()
    params = list(model.parameters()) + ([] if distiller is None else list(distiller.parameters()))
    losses = []
    bar = tqdm(loader, desc=f"epoch {epoch}/{max_epochs}", disable=not spec.progress, leave=False,
               dynamic_ncols=True)
    for batch in bar:
        lr, beta1 = one_cycle(step, total_steps, cfg.schedule)
        set_hyperparameters(optimizer, lr, beta1, cfg.beta2)
        batch = batch_to(batch, device)
        loss, _ = model.loss(model(batch), batch) if distiller is None else distiller.loss(model, batch)
        optimizer.zero_grad(set_to_none=True)
        loss.backward()
        torch.nn.utils.clip_grad_norm_(params, cfg.grad_clip, foreach=True)
        optimizer.step()
        if ema is not None:
            ema.update(model)
        step += 1
        losses.append(float(loss.detach()))
        bar.set_postfix(loss=f"{losses[-1]:.3f}", lr=f"{lr:.2e}")
    return step, sum(losses) / max(len(losses), 1)


def hand_over_test(spec: RunSpec, frames: list[str], labels: dict[str, Labels]) -> None:
    """Write the test prediction files and their evaluation into `spec.handoff` as `lerojd predict` and
    `lerojd evaluate` write them, each under the key of the call the workflow makes (lerojd.training.handoff)."""
    folder, split_file = Path(spec.handoff), Path(spec.split_dir) / "test.txt"
    handoff.clear(folder)
    predictions = folder / handoff.PREDICTIONS
    write_prediction_folder(predictions, frames, labels)
    predict_key = handoff.predict_key(weights=spec.weights_out, data_root=spec.data_root, split_file=split_file,
                                      base=spec.base, thin=spec.thin, modality=spec.modality, batch_size=None,
                                      device=spec.device)
    gt_dir = VodLayout(spec.data_root).label(frames[0]).parent
    evaluate_folder(gt_dir=gt_dir, pred_dir=predictions, out=folder / handoff.METRICS,
                    regions_file=spec.regions_file, recall_points=spec.recall_points, frames_file=split_file)
    evaluate_key = handoff.evaluate_key(pred_dir=predictions, gt_dir=gt_dir, frames_file=split_file,
                                        regions_file=spec.regions_file, recall_points=spec.recall_points, iou="vod")
    for name, key in ((handoff.PREDICTIONS, predict_key), (handoff.METRICS, evaluate_key)):
        if key is not None:  # None: an input file vanished meanwhile; the commands then compute afresh
            handoff.store_key(folder, name, key)


def run_record(spec: RunSpec, run_config: dict, precision: str) -> dict:
    """What a checkpoint's "run" says of the training that wrote it (the resolved config by its digest)."""
    return {"modality": spec.modality, "stage": spec.stage, "seed": spec.seed, "config_digest": digest(run_config),
            "continue_schedule": spec.continue_schedule, "init_digest": file_digest(spec.init),
            "precision": precision}


def resume_key(spec: RunSpec, run: dict, device_type: str) -> str:
    """The digest a `last.pt` must carry for this run to continue from it: the run record (config digest,
    seed, stage, init weights, precision), the device type and the data it reads: the data root and the bytes
    of every input file (split, index sets, a KD student's teacher weights and index sets). A checkpoint of
    other data, other settings or another device is never continued."""
    inputs = [spec.base, spec.thin] + [Path(spec.split_dir) / f"{s}.txt" for s in ("train", "val", "test")]
    inputs += [] if spec.kd is None else spec.kd.input_files()  # the teacher's weights and index sets
    return digest({**run, "device": device_type, "data_root": str(Path(spec.data_root).resolve()),
                   "inputs": [file_digest(p) for p in inputs]})


def selection_score(metrics: dict, cfg: TrainConfig) -> float:
    return float(metrics[cfg.select_region]["mAP"][cfg.select_kind])


def keep_training(epochs_done: int, best_epoch: int, max_epochs: int, cfg: TrainConfig) -> bool:
    """The stopping rule: below max_epochs, and either below min_epochs, before the first validated epoch
    (`val_from`), or fewer than `patience` epochs since the best one (epochs counted from 1; best_epoch 0 =
    none yet)."""
    if epochs_done >= max_epochs:
        return False
    if epochs_done < max(cfg.min_epochs, cfg.first_val_epoch(max_epochs)):
        return True
    return epochs_done - best_epoch < cfg.patience


@dataclass
class TrainerState:
    """What the epochs of a run have found so far; a checkpoint's "trainer", as plain data (to_dict)."""

    best_score: float = -math.inf  # the selection metric of the best epoch
    best_epoch: int = 0  # 0: no epoch validated yet
    best_val: dict | None = None  # the best epoch's val metrics
    history: list[dict] = field(default_factory=list)  # per epoch: {"epoch", "loss", "val_selection"}
    elapsed_s: float = 0.0  # time in epochs, over every process that worked on the run

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict) -> TrainerState:
        return cls(**d)

    def record(self, epoch: int, loss: float, score: float | None, val: dict | None) -> bool:
        """Add an epoch (score None: not validated); whether it is the new best."""
        self.history.append({"epoch": epoch, "loss": loss, "val_selection": score})
        improved = score is not None and score > self.best_score
        if improved:
            self.best_score, self.best_epoch, self.best_val = score, epoch, val
        return improved


def summary(spec: RunSpec, run: dict, run_config: dict, state: TrainerState, test: dict, *, epochs_run: int,
            max_epochs: int, inherited_epoch: int, wall_time_s: float, device, frames: dict) -> dict:
    """The metrics JSON of a finished run: what ran, how the model was selected, val and test metrics."""
    cfg = spec.train_config
    return {
        "config_digest": run["config_digest"], "seed": spec.seed, "modality": spec.modality,
        "stage": spec.stage, "init": None if spec.init is None else str(spec.init),
        "init_digest": run["init_digest"], "continue_schedule": spec.continue_schedule,
        "epochs_run": epochs_run, "max_epochs": max_epochs, "stopped_early": epochs_run < max_epochs,
        "best_epoch": state.best_epoch, "global_best_epoch": inherited_epoch + state.best_epoch,
        "selection": {"region": cfg.select_region, "kind": cfg.select_kind, "best": state.best_score},
        "val_selection": [h["val_selection"] for h in state.history],
        "train_loss": [h["loss"] for h in state.history],
        "wall_time_s": wall_time_s, "device": str(device), "precision": run["precision"], "frames": frames,
        "val": state.best_val,
        "test": test, "evaluation": evaluation_config(spec), "config": run_config,
        "code_version": checkpoint.code_version(),
    }


def train(spec: RunSpec) -> dict:
    """Run (or resume) one training; returns the metrics written to `spec.metrics_out`.

    Torch's global determinism setting is restored and the log closed on return, so that the engine can
    be called in-process (tests, notebooks) without side effects.
    """
    with runlock.hold(Path(spec.weights_out).parent, "lerojd train"):  # one writer per run folder
        return _train_logged(spec)


def _train_logged(spec: RunSpec) -> dict:
    previous = (torch.are_deterministic_algorithms_enabled(),
                torch.is_deterministic_algorithms_warn_only_enabled())
    log = make_logger(Path(spec.log), echo=spec.progress)
    keep_log_history(spec, log)
    try:
        return _train(spec, log)
    except LerojdError as err:
        log.error("error: %s", err)  # in the training's own log too, which Snakemake shows for a failed job
        raise
    finally:
        torch.use_deterministic_algorithms(previous[0], warn_only=previous[1])
        for handler in list(log.handlers):
            handler.close()
            log.removeHandler(handler)


def _train(spec: RunSpec, log: logging.Logger) -> dict:
    trainer = Trainer(spec, log)  # set up, and initialised from `--init`
    trainer.resume()
    trainer.log_start()
    while keep_training(trainer.epoch, trainer.state.best_epoch, trainer.max_epochs, spec.train_config):
        trainer.fit_epoch()
    return trainer.finish()


class Trainer:
    """One run of `lerojd train`, in the steps of this module's docstring: set up (seeds, data, model, KD,
    optimiser, schedule) and initialised from another run (`--init`) on construction; then `resume` this run,
    `fit_epoch` while the stopping rule says so, and `finish` (the selected epoch on test, the outputs)."""

    def __init__(self, spec: RunSpec, log: logging.Logger):
        self.spec, self.log, self.t_start = spec, log, time.perf_counter()
        cfg = self.cfg = spec.train_config
        if cfg.select_region not in spec.regions:  # the val metric that selects the epoch must be evaluated
            raise ConfigError(f"train config select_region: {cfg.select_region!r} is not one of the evaluation "
                              f"regions ({', '.join(spec.regions)})")
        self.run_config = resolved_config(spec)
        self.device = choose_device(spec.device)
        # part of the run: a bf16 run never resumes an fp32 one
        self.precision = resolve_precision(cfg.precision, self.device)
        self.run = run_record(spec, self.run_config, self.precision)
        self.key = resume_key(spec, self.run, self.device.type)

        # 1. determinism and seeds
        if cfg.deterministic:
            os.environ.setdefault("CUBLAS_WORKSPACE_CONFIG", ":4096:8")
            torch.use_deterministic_algorithms(True, warn_only=True)
            torch.backends.cudnn.benchmark = False
        checkpoint.seed_everything(spec.seed)

        # 2. data and model (in this order: each draws from the seeded RNGs)
        self.data = build_datasets(spec)
        self.model = build_detector(spec.model_config).to(self.device)
        self.model.precision = self.precision
        self.distiller = build_distiller(spec.kd, spec.model_config, self.device, self.precision)  # None: no KD
        self.optimizer = make_optimizer(self.model if self.distiller is None
                                        else torch.nn.ModuleList([self.model, self.distiller]), cfg)
        self.n_train = len(self.data["train"])
        self.steps_per_epoch = len(epoch_batches(self.n_train, cfg.batch_size, spec.seed, 0, drop_last=cfg.drop_last))
        if self.steps_per_epoch == 0:
            raise LerojdError(f"the train split has fewer frames than batch_size {cfg.batch_size} with drop_last")
        self.max_epochs = cfg.max_epochs(spec.stage)
        self.step, self.total_steps, self.inherited_epoch = 0, self.max_epochs * self.steps_per_epoch, 0
        self._initialise()
        # the weights that val, test and the outputs see: an EMA of the trained ones (from the initial weights), or
        # those (lerojd.training.ema)
        self.ema = WeightAverage(self.model, cfg.ema_decay) if cfg.ema_decay > 0 else None
        self.evaluated = self.model if self.ema is None else self.ema.averaged
        self.state, self.epoch = TrainerState(), 0
        self.ckpt_dir = Path(spec.checkpoint_dir)
        self.last_path, self.best_path = self.ckpt_dir / "last.pt", self.ckpt_dir / "best.pt"
        self.session_epochs_s = 0.0  # time spent in epochs by this process (earlier ones: state.elapsed_s)
        self.val_gt = ground_truth(self.data["val"])

    def _initialise(self) -> None:
        """3a. The weights of another run (`--init`), and with `continue_schedule` its optimiser and schedule."""
        spec = self.spec
        if spec.init is None:
            return
        init = checkpoint.load(spec.init)  # on the CPU: load_state_dict copies onto the model's device
        if init["model_config"] != spec.model_config.to_dict():
            raise ConfigError(f"{spec.init}: its model config differs from this run's (--init needs the same "
                              "model)")
        self.model.load_state_dict(init["model"])
        if spec.continue_schedule:
            # The release's MSTM hand-over (docs/deviations.md, section 1.5): Adam state and one-cycle position go on.
            self.optimizer.load_state_dict(init["optimizer"])
            self.step, self.total_steps = init["schedule"]["step"], init["schedule"]["total_steps"]
            self.inherited_epoch = init["global_epoch"]
            self.max_epochs = min(self.max_epochs, math.ceil((self.total_steps - self.step) / self.steps_per_epoch))
            if self.max_epochs < 1:
                raise LerojdError(f"{spec.init}: its one-cycle schedule has ended; nothing left to continue")
        self.log.info("initialised from %s (continue schedule: %s, step %d of %d)", spec.init,
                      spec.continue_schedule, self.step, self.total_steps)

    def resume(self) -> None:
        """3b. This run's `last.pt`, when an earlier process of the same run (its resume key) left one."""
        if not self.last_path.is_file():
            return
        last = checkpoint.load(self.last_path)  # CPU, as torch.set_rng_state needs
        # best.pt exists once an epoch was validated (before the first val_from epoch there is none yet)
        validated_yet = last["trainer"]["best_epoch"] > 0
        if last["run"].get("resume_key") != self.key or not (self.best_path.is_file() or not validated_yet):
            self.log.info("starting afresh: %s belongs to another run (config, seed or inputs differ) or best.pt "
                          "is missing", self.last_path)
            return
        self.model.load_state_dict(last["model"] if self.ema is None else last["trained_model"])
        if self.ema is not None:
            self.ema.averaged.load_state_dict(last["model"])
            self.ema.updates = last["ema_updates"]
        if self.distiller is not None:
            self.distiller.load_state_dict(last["kd"])
        self.optimizer.load_state_dict(last["optimizer"])
        self.step, self.total_steps = last["schedule"]["step"], last["schedule"]["total_steps"]
        self.epoch, self.max_epochs = last["epoch"], last["max_epochs"]
        self.state = TrainerState.from_dict(last["trainer"])
        checkpoint.set_rng_state(last["rng"])
        self.log.info("resumed from %s after epoch %d", self.last_path, self.epoch)

    def log_start(self) -> None:
        spec, cfg, data = self.spec, self.cfg, self.data
        self.log.info("run %s: modality %s, stage %s, seed %d, %d/%d/%d train/val/test frames, device %s, "
                      "precision %s (%s asked), %d steps per epoch, at most %d epochs", self.run["config_digest"][:12],
                      spec.modality, spec.stage, spec.seed, self.n_train, len(data["val"]), len(data["test"]),
                      self.device, self.precision, cfg.precision, self.steps_per_epoch, self.max_epochs)
        self.log.info("GPUs given to this process: %s", devices.allocation())
        if spec.kd is not None:
            self.log.info("KD student: variant %s, teacher %s (%s)", spec.kd.config.variant, spec.kd.teacher_weights,
                          spec.kd.teacher_modality)

    def checkpoint(self) -> dict:
        """Everything a resume needs, at the current epoch boundary (and the selected weights' file)."""
        trained = {} if self.ema is None else {"trained_model": self.model.state_dict(),
                                                "ema_updates": self.ema.updates}
        return {"model": self.evaluated.state_dict(), **trained, "model_config": self.spec.model_config.to_dict(),
                "train_config": self.cfg.to_dict(), "run": {**self.run, "resume_key": self.key},
                "optimizer": self.optimizer.state_dict(),
                "schedule": {"step": self.step, "total_steps": self.total_steps},
                "epoch": self.epoch, "global_epoch": self.inherited_epoch + self.epoch, "max_epochs": self.max_epochs,
                "rng": checkpoint.rng_state(), "trainer": self.state.to_dict(),
                **({} if self.distiller is None else {"kd": self.distiller.state_dict()})}

    def fit_epoch(self) -> None:
        """4. One epoch, its val evaluation (from the first `val_from` epoch on), best.pt and last.pt."""
        spec, cfg, t_epoch = self.spec, self.cfg, time.perf_counter()
        batches = epoch_batches(self.n_train, cfg.batch_size, spec.seed, self.epoch, drop_last=cfg.drop_last)
        self.step, loss = train_epoch(self.model, make_loader(self.data["train"], batches, cfg.num_workers),
                                      self.optimizer, spec, self.step, self.total_steps, self.device, self.epoch + 1,
                                      self.max_epochs, self.distiller, self.ema)
        self.epoch += 1
        validated = self.epoch >= cfg.first_val_epoch(self.max_epochs)  # earlier epochs are never selected
        val = evaluate_split(self.evaluated, self.data["val"], self.val_gt, self.device, cfg.eval_batch_size,
                             spec.regions, spec.recall_points) if validated else None
        score = selection_score(val, cfg) if validated else None
        improved = self.state.record(self.epoch, loss, score, val)
        self.state.elapsed_s += time.perf_counter() - t_epoch
        self.session_epochs_s += time.perf_counter() - t_epoch
        if improved:
            checkpoint.save(self.best_path, self.checkpoint())
        checkpoint.save(self.last_path, self.checkpoint())
        val_text = (f"val {cfg.select_region} {cfg.select_kind} mAP {score:.2f}{' (best)' if improved else ''}"
                    if validated else f"no val before epoch {cfg.first_val_epoch(self.max_epochs)}")
        self.log.info("epoch %d/%d: loss %.4f, %s (%.1f s)", self.epoch, self.max_epochs, loss, val_text,
                      time.perf_counter() - t_epoch)

    def finish(self) -> dict:
        """5. The selected (best) epoch on test; the weights, the metrics JSON, the hand-over; the checkpoints
        removed (unless kept). Returns the metrics."""
        spec, cfg, data = self.spec, self.cfg, self.data
        best = checkpoint.load(self.best_path)
        self.evaluated.load_state_dict(best["model"])
        test_labels = predict_labels(self.evaluated, data["test"], self.device, cfg.eval_batch_size)
        test = evaluate(ground_truth(data["test"]), test_labels, regions=spec.regions,
                        recall_points=spec.recall_points)
        # wall time: the epochs of every process that worked on this run, plus this one's set-up and test
        wall_time_s = self.state.elapsed_s + (time.perf_counter() - self.t_start - self.session_epochs_s)
        metrics = summary(spec, self.run, self.run_config, self.state, test, epochs_run=self.epoch,
                          max_epochs=self.max_epochs, inherited_epoch=self.inherited_epoch, wall_time_s=wall_time_s,
                          device=self.device, frames={k: len(v) for k, v in data.items()})
        checkpoint.save(spec.weights_out, {k: v for k, v in best.items()
                                           if k not in ("format", "code_version", "trained_model", "ema_updates")})
        write_json(spec.metrics_out, metrics)
        if spec.handoff is not None:
            hand_over_test(spec, data["test"].frames, test_labels)
        self.log.info("done: best epoch %d (val %.2f), test %s %s mAP %.2f, %.1f s", self.state.best_epoch,
                      self.state.best_score, cfg.select_region, cfg.select_kind, selection_score(test, cfg),
                      metrics["wall_time_s"])
        restore_log(spec, self.log)
        if not spec.keep_checkpoints:
            for path in (self.last_path, self.best_path, log_history_path(spec)):
                path.unlink(missing_ok=True)
            with contextlib.suppress(OSError):  # a finished run keeps no empty checkpoint folder
                self.ckpt_dir.rmdir()
        return metrics
