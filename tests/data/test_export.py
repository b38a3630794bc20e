"""`lerojd export`: a frame's clouds and boxes as PLY / PCD, read back with open3d and compared with the files.

Expected values come from the hand-written tiny VoD (tests/support/tiny_vod.py): raw `.bin` rows moved by the
inverse of its lidar -> radar transform, the radar rows as written, and its radar-frame ground truth.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from lerojd import cli
from lerojd.commands.export import BOX_EDGES, CLASS_COLOURS, SENSOR_COLOURS, ThinSpec, export_frame, parse_thin
from lerojd.data import thinout
from lerojd.data.boxes import box_corners
from lerojd.data.indexsets import IndexSet
from lerojd.data.vod import VodLayout, read_lidar, read_radar, write_points
from lerojd.errors import ConfigError, DataError
from tests.support.tiny_vod import T_LIDAR_RADAR, write_tiny_vod

o3d = pytest.importorskip("open3d", reason="open3d is not importable here (it needs the system library libusb-1.0)")

REPO = Path(__file__).resolve().parents[2]
T_RADAR_LIDAR = np.linalg.inv(T_LIDAR_RADAR)


@pytest.fixture(scope="module")
def vod(tmp_path_factory):
    return write_tiny_vod(tmp_path_factory.mktemp("vod"), n_frames=3, split=(1, 1, 1))


def to_radar(xyz: np.ndarray) -> np.ndarray:
    return xyz.astype(np.float64) @ T_RADAR_LIDAR[:3, :3].T + T_RADAR_LIDAR[:3, 3]


def index_sets(vod, tmp_path, frame):
    """A base set keeping every other raw row and a thinned set keeping every third base row, saved."""
    raw = read_lidar(VodLayout(vod["root"]).lidar_bin(frame))
    base_rows, thin_rows = np.arange(0, len(raw), 2), np.arange(0, len(raw) // 2, 3)
    base, thin = tmp_path / "base.npz", tmp_path / "thin.npz"
    IndexSet([frame], [base_rows]).save(base)
    IndexSet([frame], [thin_rows]).save(thin)
    return raw, base_rows, thin_rows, base, thin


@pytest.mark.parametrize("fmt", ["ply", "pcd"])
def test_clouds_read_back_equal_the_frame_in_the_radar_frame(vod, tmp_path, fmt):
    frame = vod["frames"][1]
    raw, base_rows, thin_rows, base, thin = index_sets(vod, tmp_path, frame)
    out = tmp_path / "out"
    record = export_frame(root=vod["root"], frame=frame, out_dir=out, base=base,
                          thin=[ThinSpec("voxel", 8, thin)], fmt=fmt)
    expected = {
        "lidar": to_radar(raw[base_rows, :3]),
        "radar": read_radar(VodLayout(vod["root"]).radar_bin(frame))[:, :3].astype(np.float64),
        "lidar_voxel_f8": to_radar(raw[base_rows[thin_rows], :3]),
    }
    assert list(record["clouds"]) == list(expected)
    for name, xyz in expected.items():
        cloud = o3d.io.read_point_cloud(str(out / f"{frame}_{name}.{fmt}"))
        points = np.asarray(cloud.points)
        assert record["clouds"][name]["points"] == len(xyz) == len(points)
        np.testing.assert_allclose(points, xyz, atol=1e-5)  # the files keep the float32 coordinates
        colour = SENSOR_COLOURS["radar" if name == "radar" else "lidar"]
        np.testing.assert_allclose(np.asarray(cloud.colors), np.tile(colour, (len(xyz), 1)), atol=1 / 255)
    assert json.loads((out / f"{frame}_export.json").read_text()) == record


def test_boxes_are_eight_corners_and_fourteen_edges_per_label(vod, tmp_path):
    frame = vod["frames"][0]
    record = export_frame(root=vod["root"], frame=frame, out_dir=tmp_path)
    truth_boxes, truth_names = vod["truth"][frame]
    lines = o3d.io.read_line_set(str(tmp_path / f"{frame}_boxes.ply"))
    corners, edges = np.asarray(lines.points), np.asarray(lines.lines)
    assert corners.shape == (8 * len(truth_boxes), 3)
    assert edges.shape == (len(BOX_EDGES) * len(truth_boxes), 2)
    # labels on disk are rounded to 1e-4 m / rad, so the corners agree to a few 1e-4 m
    np.testing.assert_allclose(corners, box_corners(truth_boxes).reshape(-1, 3), atol=2e-3)
    np.testing.assert_array_equal(edges[:len(BOX_EDGES)], BOX_EDGES)
    np.testing.assert_array_equal(edges[len(BOX_EDGES):2 * len(BOX_EDGES)], BOX_EDGES + 8)
    colours = np.asarray(lines.colors).reshape(len(truth_boxes), len(BOX_EDGES), 3)
    for colour, name in zip(colours, truth_names, strict=True):
        np.testing.assert_allclose(colour, np.tile(CLASS_COLOURS[name], (len(BOX_EDGES), 1)), atol=1 / 255)
    assert [item["class"] for item in record["boxes"]["items"]] == truth_names
    np.testing.assert_allclose([item["box"][:6] for item in record["boxes"]["items"]], truth_boxes[:, :6],
                               atol=2e-3)


def test_a_frame_without_radar_points_gets_no_radar_file(vod, tmp_path):
    root = tmp_path / "vod"
    frame = vod["frames"][2]
    subprocess.run(["cp", "-r", str(vod["root"]), str(root)], check=True)
    write_points(VodLayout(root).radar_bin(frame), np.zeros((0, 7), np.float32))
    out = tmp_path / "out"
    (out / f"{frame}_radar.ply").parent.mkdir(parents=True)
    (out / f"{frame}_radar.ply").write_text("stale")
    record = export_frame(root=root, frame=frame, out_dir=out)
    assert record["clouds"]["radar"] == {"file": None, "points": 0, "colour": list(SENSOR_COLOURS["radar"])}
    assert not (out / f"{frame}_radar.ply").exists()
    assert (out / f"{frame}_lidar.ply").is_file()


def test_an_unknown_frame_is_one_clear_error_and_writes_nothing(vod, tmp_path, capsys):
    out = tmp_path / "out"
    code = cli.main(["export", "--data-root", str(vod["root"]), "--frame", "00099", "--out-dir", str(out)])
    err = capsys.readouterr().err
    assert code == 2
    assert "lerojd export: error: frame 00099: not in the VoD root" in err and "00099.bin" in err
    assert not out.exists()


def test_bad_requests_name_what_is_wrong(vod, tmp_path):
    frame = vod["frames"][0]
    with pytest.raises(ConfigError, match="5-digit frame id"):
        export_frame(root=vod["root"], frame="42", out_dir=tmp_path)
    with pytest.raises(ConfigError, match="--thin needs --base"):
        export_frame(root=vod["root"], frame=frame, out_dir=tmp_path, thin=[ThinSpec("knn", 4, tmp_path / "x")])
    other = tmp_path / "other.npz"
    IndexSet([vod["frames"][1]], [np.arange(3)]).save(other)
    with pytest.raises(DataError, match=rf"other\.npz: frame {frame} is not in this index set"):
        export_frame(root=vod["root"], frame=frame, out_dir=tmp_path, base=other)
    with pytest.raises(ConfigError, match="unknown strategy 'grid'"):
        parse_thin("grid:4:x.npz")
    with pytest.raises(ConfigError, match="not 2"):
        parse_thin("knn:3:x.npz")
    assert parse_thin("knn:f4:a:b.npz") == ThinSpec("knn", 4, Path("a:b.npz"))
    assert not list(tmp_path.glob("*.ply"))


def readme_command(name: str) -> str:
    """The README's `.venv/bin/lerojd <name>` command, backslash continuations joined."""
    text = (REPO / "README.md").read_text()
    match = re.search(rf"^\.venv/bin/lerojd {name} (?:.*\\\n)*.*$", text, flags=re.MULTILINE)
    assert match, f"README.md shows no `.venv/bin/lerojd {name}` command"
    return match.group(0).split("  #")[0].replace("\\\n", " ")


def test_the_readme_export_command_runs_as_typed(vod, tmp_path):
    """The command as printed in README.md, run from a checkout-like folder whose results/ holds the
    tiny VoD with a base and a voxel-thinned index set at the workflow's paths."""
    work = tmp_path / "work"
    data = work / "results" / "data"
    data.mkdir(parents=True)
    (work / ".venv").symlink_to(Path(sys.executable).parents[1])
    (data / "vod").symlink_to(vod["root"])
    base = IndexSet.load(vod["base"])
    base.save(data / "base" / "indices.npz")
    layout = VodLayout(vod["root"])
    kept = [thinout.thin("voxel", read_lidar(layout.lidar_bin(f))[base[f], :3], "1/16", seed=(0, int(f)))
            for f in base.frames]
    IndexSet(base.frames, kept).save(data / "thin" / "voxel" / "f16" / "indices.npz")
    command = readme_command("export")
    env = {**os.environ, "PATH": f"{Path(sys.executable).parent}:{os.environ['PATH']}"}
    result = subprocess.run(["bash", "-c", command], cwd=work, env=env, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    out = Path(re.search(r"--out-dir (\S+)", command).group(1))
    frame = re.search(r"--frame (\d{5})", command).group(1)
    record = json.loads((work / out / f"{frame}_export.json").read_text())
    assert record["clouds"]["lidar_voxel_f16"]["points"] == len(base[frame]) // 16
    assert (work / out / record["clouds"]["lidar_voxel_f16"]["file"]).is_file()
    assert len(record["boxes"]["items"]) == len(vod["truth"][frame][0])
