"""rio10 from Python: RIO10 camera re-localization scoring over the C++ libraries of `rio10`.

The functions call the same library code as the command-line verbs (never the executable), so
numbers and messages are the same: ``evaluate`` is ``rio10 eval``, ``validate`` is
``rio10 validate``, ``filters`` is ``rio10 filters``; docs/PYTHON.md documents every call.

    import numpy as np, rio10
    poses = rio10.read_poses(matrices, frames=frame_ids, convention="camera-to-world")
    result = rio10.evaluate(poses, data="ROOT", split="val")
    print(rio10.latex_row(result.summary, "my method"))
    rio10.plot.cumulative_curves({"my method": result.summary}, "fig8_4.pdf")
"""
from __future__ import annotations

import dataclasses
import json
import os
import pathlib
import tempfile
import warnings
from typing import Any, Mapping, Optional, Sequence, Union

import numpy as np

from . import _core
from ._core import Rio10Error

__all__ = [
    "Rio10Error", "Rio10Warning", "CONVENTIONS", "Poses", "ValidationReport", "Evaluation",
    "StatsTable", "read_poses", "validate", "evaluate", "read_errors", "filters",
    "read_stats", "read_depth", "intrinsics", "dcre", "render", "retrieval", "objects", "latex_row",
    "latex_table", "plot",
]

PathLike = Union[str, os.PathLike]
CONVENTIONS = ("camera-to-world", "world-to-camera", "kapture")
STATS_COLUMNS = ("NSSD", "NCCOEFF", "SemanticChange", "GeometricChange", "VoL", "Context",
                 "PoseNovelity")


class Rio10Warning(UserWarning):
    """A pose-file warning (a normalised quaternion, ...) or an evaluation remark."""


def _is_path(value: Any) -> bool:
    return isinstance(value, (str, os.PathLike))


def _path(value: Optional[PathLike]) -> Optional[pathlib.Path]:
    return None if value is None else pathlib.Path(value)


def _warn_problems(problems_text: str, errors: bool = False) -> None:
    """One warning per printed problem (with its hint lines), as `rio10 eval` prints them."""
    block: list[str] = []
    blocks: list[list[str]] = []
    for line in problems_text.splitlines():
        if line.startswith("  ") and block:
            block.append(line)
        else:
            block = [line]
            blocks.append(block)
    for lines in blocks:
        if errors or ": error:" not in lines[0]:
            warnings.warn("\n".join(lines), Rio10Warning, stacklevel=3)


@dataclasses.dataclass(frozen=True)
class Poses:
    """A parsed pose file: usable records (camera-to-world) and every problem found."""

    name: str
    convention: str
    frames: list
    quaternions: np.ndarray  # (N, 4) qw qx qy qz, world_from_cam, unit norm
    translations: np.ndarray  # (N, 3) camera centres in metres
    confidence: np.ndarray  # (N,) NaN where a line has no 9th column
    lines: list
    non_finite_frames: list  # NaN/Inf lines: counted as not predicted
    problems: list  # dicts: severity, code, line, other_line, text, message, hint
    problems_text: str  # as `rio10 eval` prints them
    error_count: int
    warning_count: int
    usable: bool
    _file: Any = dataclasses.field(repr=False, compare=False)

    @classmethod
    def _of(cls, core_file) -> "Poses":
        records = core_file.records
        return cls(core_file.name, core_file.convention, records["frames"],
                   records["quaternions"], records["translations"], records["confidence"],
                   records["lines"], core_file.non_finite_frames, core_file.problems,
                   core_file.problems_text, core_file.error_count, core_file.warning_count,
                   core_file.usable, core_file)

    def __len__(self) -> int:
        return len(self.frames)

    def matrices(self) -> np.ndarray:
        """(N, 4, 4) camera-to-world matrices."""
        w, x, y, z = self.quaternions.T
        out = np.zeros((len(self), 4, 4))
        out[:, 0, 0] = 1 - 2 * (y * y + z * z)
        out[:, 0, 1] = 2 * (x * y - z * w)
        out[:, 0, 2] = 2 * (x * z + y * w)
        out[:, 1, 0] = 2 * (x * y + z * w)
        out[:, 1, 1] = 1 - 2 * (x * x + z * z)
        out[:, 1, 2] = 2 * (y * z - x * w)
        out[:, 2, 0] = 2 * (x * z - y * w)
        out[:, 2, 1] = 2 * (y * z + x * w)
        out[:, 2, 2] = 1 - 2 * (x * x + y * y)
        out[:, :3, 3] = self.translations
        out[:, 3, 3] = 1
        return out

    def as_dict(self) -> dict:
        """frame id -> 4x4 camera-to-world matrix."""
        return dict(zip(self.frames, self.matrices()))

    def rows(self) -> np.ndarray:
        """(N, 7) rows qw qx qy qz tx ty tz, camera-to-world."""
        return np.hstack([self.quaternions, self.translations])


def _array_convention(convention: Optional[str]) -> str:
    if convention is None:
        raise ValueError("poses given as an array or a dict need an explicit convention= "
                         "('camera-to-world' or 'world-to-camera'): it is never guessed")
    if convention == "kapture":
        raise ValueError("convention 'kapture' names a file format (trajectories.txt); for an "
                         "array or a dict give 'camera-to-world' or 'world-to-camera'")
    if convention not in CONVENTIONS:
        raise ValueError(f"unknown convention '{convention}' (camera-to-world, "
                         "world-to-camera or kapture)")
    return convention


def read_poses(source, *, convention: Optional[str] = None, frames: Optional[Sequence[str]] = None,
               confidence=None, name: Optional[str] = None, warn: bool = True) -> Poses:
    """Reads poses with the parser of `rio10 eval` and `rio10 validate`.

    ``source``: a pose file (str or pathlib.Path, gzip accepted; ``convention`` defaults to
    camera-to-world as on the command line), a numpy array with ``frames`` (N frame ids) of
    shape (N, 4, 4) matrices or (N, 7) / (N, 8) rows ``qw qx qy qz tx ty tz [confidence]``, or
    a dict frame id -> 4x4 matrix or 7/8-vector. Arrays and dicts need ``convention``
    explicitly. Rows of an array are lines 1..N in the messages. Problems are kept in the
    result (``usable`` False on an error) and warnings are issued as Rio10Warning.
    Raises Rio10Error when the file cannot be read or decompressed.
    """
    if isinstance(source, Poses):
        return source
    if _is_path(source):
        core_file = _core.read_pose_file(pathlib.Path(source), convention or "camera-to-world")
    else:
        conv = _array_convention(convention)
        label = name or ("<dict>" if isinstance(source, Mapping) else "<array>")
        if isinstance(source, Mapping):
            frames = [str(f) for f in source.keys()]
            values = [np.asarray(v, dtype=float) for v in source.values()]
            shapes = {v.shape for v in values}
            if len(shapes) > 1:
                raise ValueError(f"{label}: every value must have the same shape, found {shapes}")
            array = np.stack(values) if values else np.zeros((0, 7))
        else:
            array = np.asarray(source, dtype=float)
            if frames is None:
                raise ValueError("an array of poses needs frames=[frame ids], one per pose")
            frames = [str(f) for f in frames]
        if array.ndim == 3:
            rows = _core.matrix_rows(frames, array, label)
        elif array.ndim == 2 and array.shape[1] in (7, 8):
            if array.shape[1] == 8:
                if confidence is not None:
                    raise ValueError("confidence given twice: as the 8th column and confidence=")
                confidence = array[:, 7]
            rows = array[:, :7]
        else:
            raise ValueError(f"{label}: poses must have shape (N, 4, 4), (N, 7) or (N, 8), "
                             f"not {array.shape}")
        conf = None if confidence is None else np.asarray(confidence, dtype=float)
        text = _core.pose_text(frames, np.ascontiguousarray(rows), conf)
        core_file = _core.parse_pose_text(text, label, conv)
    poses = Poses._of(core_file)
    if warn:
        _warn_problems(poses.problems_text)
    return poses


@dataclasses.dataclass(frozen=True)
class ValidationReport:
    """`rio10 validate`'s report: ``json`` as `--json` prints it, ``text`` as without."""

    usable: bool
    json: dict
    text: str


def validate(predictions, *, split: str, data: Optional[PathLike] = None,
             ground_truth: Optional[PathLike] = None, convention: Optional[str] = None,
             frames: Optional[Sequence[str]] = None, max_problems: int = 100) -> ValidationReport:
    """Checks poses against the frames of a split, as `rio10 validate` (exactly one of
    ``data=ROOT`` or ``ground_truth=FILE``). ``predictions`` as in read_poses."""
    if (data is None) == (ground_truth is None):
        raise ValueError("give exactly one of ground_truth=FILE or data=ROOT")
    if _is_path(predictions):
        report = _core.validate_file(pathlib.Path(predictions), split, _path(data),
                                     _path(ground_truth), convention or "camera-to-world",
                                     max_problems)
    else:
        poses = read_poses(predictions, convention=convention, frames=frames, warn=False)
        report = _core.validate_loaded(poses._file, split, _path(data), _path(ground_truth))
    return ValidationReport(report["usable"], report["json"], report["text"])


@dataclasses.dataclass(frozen=True)
class Evaluation:
    """`rio10 eval`'s results: per predicted frame (ground-truth order, as errors.txt) dt, dr,
    DCRE; ``summary`` is summary.json as a dict, ``summary_text`` summary.txt."""

    frames: list
    dt_m: np.ndarray
    dr_deg: np.ndarray
    dcre: np.ndarray  # -1 only in errors files of the official evaluator (unmeasured)
    confidence: np.ndarray  # NaN without a 9th column
    summary: dict
    summary_text: str
    errors_text: str  # errors.txt, byte for byte

    @property
    def metrics(self) -> dict:
        """The Tbl. 8.1 numbers (summary.json ``metrics``)."""
        return self.summary["metrics"]

    def write_errors(self, path: PathLike) -> pathlib.Path:
        path = pathlib.Path(path)
        path.write_text(self.errors_text)
        return path

    def to_dataframe(self):
        """The per-frame errors as a pandas DataFrame (needs pandas)."""
        import pandas  # optional: only this method needs it
        return pandas.DataFrame({"frame": self.frames, "dt_m": self.dt_m, "dr_deg": self.dr_deg,
                                 "dcre": self.dcre, "confidence": self.confidence})


def evaluate(predictions, *, data: PathLike, split: str = "val",
             ground_truth: Optional[PathLike] = None, intrinsics: Optional[PathLike] = None,
             stats: Optional[PathLike] = None, depth_store: Optional[PathLike] = None,
             convention: Optional[str] = None, frames: Optional[Sequence[str]] = None,
             behind_camera_fails: bool = False, jobs: int = 0,
             out: Optional[PathLike] = None) -> Evaluation:
    """Scores predictions against a split, as `rio10 eval` (the same keyword names as its
    options). ``predictions``: a pose file, a Poses, or an array / dict as in read_poses.
    With ``out`` it also writes errors.txt, summary.json, summary.txt and report.html there.
    Raises Rio10Error with the CLI's message when an input is unusable; the pose file's
    problems are warnings (Rio10Warning), and its errors are listed in the exception."""
    if _is_path(predictions):
        poses = read_poses(predictions, convention=convention, warn=False)
        shown = str(predictions)
    else:
        poses = read_poses(predictions, convention=convention, frames=frames, warn=False)
        shown = poses.name
    _warn_problems(poses.problems_text)
    if not poses.usable:
        raise Rio10Error(f"{shown} is unusable ({poses.error_count} errors, {len(poses)} usable "
                         f"lines)\n{poses.problems_text}".rstrip("\n"))
    result = _core.evaluate(poses._file, pathlib.Path(data), split, _path(ground_truth),
                            _path(intrinsics), _path(stats), _path(depth_store),
                            behind_camera_fails, jobs, _path(out))
    summary = result["summary"]
    stats_part = summary.get("stats")
    if isinstance(stats_part, dict) and stats_part.get("frames_without_stats", 0) > 0:
        warnings.warn(
            f"{stats}: {stats_part['frames_without_stats']} of "
            f"{summary['frames']['ground_truth']} ground-truth frames have no row; the "
            f"challenge filters and change correlation count only the "
            f"{stats_part['frames_with_stats']} with one", Rio10Warning, stacklevel=2)
    return Evaluation(result["frames"], result["dt_m"], result["dr_deg"], result["dcre"],
                      result["confidence"], summary, result["summary_text"],
                      result["errors_text"])


def read_errors(path: PathLike) -> dict:
    """errors.txt (ours or the official evaluator's) as arrays: frames, dt_m, dr_deg, dcre."""
    return _core.read_errors_file(pathlib.Path(path))


def filters(*, stats: PathLike, errors: Union[None, PathLike, Evaluation] = None,
            split: Optional[str] = None) -> dict:
    """The nine challenge filters of stats.txt with their frame counts, and e_f(0.15) of each
    with ``errors`` (an errors.txt or an Evaluation), as `rio10 filters`. Returns ``filters``
    (the list `--json` prints), ``table`` (its text), ``frames``, ``inferred_split``,
    ``unmeasured_frames``."""
    if isinstance(errors, Evaluation):
        # The evaluated split, not one inferred from a temporary errors.txt.
        split = split or errors.summary.get("split")
        with tempfile.TemporaryDirectory(prefix="rio10-") as folder:
            return filters(stats=stats, errors=errors.write_errors(
                pathlib.Path(folder) / "errors.txt"), split=split)
    result = _core.score_filters(pathlib.Path(stats), _path(errors), split)
    if result["inferred_split"] is not None:
        warnings.warn(f"scoring the rows of the {result['inferred_split']} split (the split of "
                      f"{errors}'s frames; split= to choose)", Rio10Warning, stacklevel=2)
    if result["unmeasured_frames"] > 0:
        warnings.warn(f"{result['unmeasured_frames']} frames of {errors} have DCRE -1 (the "
                      "official evaluator's mark for a frame without a depth map): counted as "
                      "failures", Rio10Warning, stacklevel=2)
    return result


@dataclasses.dataclass(frozen=True)
class StatsTable:
    """stats.txt: one row per frame, ``values`` (N, 7) in the order of ``columns``."""

    frames: list
    values: np.ndarray
    columns: tuple
    lines: list

    def column(self, name: str) -> np.ndarray:
        return self.values[:, self.columns.index(name)]

    def to_dataframe(self):
        """A pandas DataFrame indexed by frame (needs pandas)."""
        import pandas  # optional: only this method needs it
        frame = pandas.DataFrame(self.values, columns=list(self.columns))
        frame.index = pandas.Index(self.frames, name="frame")
        return frame


def read_stats(path: PathLike, *, as_dataframe: Optional[bool] = None):
    """Reads stats.txt with the reader of `rio10 eval --stats`. Returns a StatsTable, or a
    pandas DataFrame when ``as_dataframe`` is True (None: a DataFrame when pandas imports)."""
    raw = _core.read_stats(pathlib.Path(path))
    table = StatsTable(raw["frames"], raw["values"], tuple(raw["header"][1:]), raw["lines"])
    if as_dataframe is None:
        import importlib.util
        as_dataframe = importlib.util.find_spec("pandas") is not None
    return table.to_dataframe() if as_dataframe else table


def intrinsics(sequence: str, *, data: Optional[PathLike] = None) -> dict:
    """fx, fy, cx, cy, width_px, height_px of a sequence (the dataset's intrinsics.txt, else
    the official ones), for the full 540 x 960 image."""
    return _core.intrinsics(sequence, _path(data))


def read_depth(path: PathLike) -> np.ndarray:
    """A 16-bit depth PNG (millimetres, 0 = no surface) as an (H, W) uint16 array, read as
    `rio10 eval` reads rendered.depth.png."""
    return _core.read_depth(pathlib.Path(path))


def _camera(intrinsics_value, image_size) -> tuple:
    """(fx, fy, cx, cy), width, height. A dict of rio10.intrinsics() is scaled to image_size
    by width as `rio10 render --sequence-id` does; a tuple is for image_size as given."""
    if isinstance(intrinsics_value, Mapping):
        values = [float(intrinsics_value[k]) for k in ("fx", "fy", "cx", "cy")]
        size = (int(intrinsics_value.get("width_px", 540)),
                int(intrinsics_value.get("height_px", 960)))
        if image_size is not None and tuple(image_size) != size:
            scale = image_size[0] / size[0]
            values = [v * scale for v in values]
            size = tuple(image_size)
    else:
        values = [float(v) for v in intrinsics_value]
        size = (540, 960) if image_size is None else tuple(image_size)
    return values, int(size[0]), int(size[1])


def _pose_rows(poses, convention: str) -> np.ndarray:
    """(N, 7) camera-to-world rows from (4, 4), (N, 4, 4), (7,), (N, 7) or a Poses."""
    if isinstance(poses, Poses):
        return poses.rows()
    array = np.asarray(poses, dtype=float)
    if array.shape in ((4, 4), (7,)):
        array = array[None]
    names = [f"pose {k}" for k in range(len(array))]
    checked = read_poses(array, frames=[f"seq01_01/frame-{k:06d}" for k in range(len(array))],
                         convention=convention, name="poses", warn=False)
    if not checked.usable or len(checked) != len(array):
        raise Rio10Error(checked.problems_text.rstrip("\n") or
                         f"{', '.join(names)}: not finite")
    return checked.rows()


def dcre(depth_mm, *, intrinsics, truth, estimate, image_size=None,
         convention: str = "camera-to-world", behind_camera_fails: bool = False) -> float:
    """DCRE of one estimated pose against the true one on a depth map (H, W) in millimetres.
    ``intrinsics``: (fx, fy, cx, cy) for ``image_size`` (default 540 x 960; scaled to the depth
    map as the official evaluator) or the dict of rio10.intrinsics(); poses 4x4 or 7-vectors."""
    values, width, height = _camera(intrinsics, image_size)
    depth = np.ascontiguousarray(depth_mm, dtype=np.uint16)
    return _core.dcre(depth, values, width, height, _pose_rows(truth, convention),
                      _pose_rows(estimate, convention), behind_camera_fails)


def render(mesh: PathLike, poses, *, intrinsics, image_size=None, labels: Optional[PathLike] = None,
           outputs: Sequence[str] = ("depth",), near_m: float = 0.1, far_m: float = 10.0,
           convention: str = "camera-to-world", jobs: int = 0) -> dict:
    """Renders a mesh (OBJ with texture, or PLY) for N poses with the renderer of
    `rio10 render`: ``outputs`` among depth (uint16 mm, (N, H, W)), instances (uint16 ids;
    with labels=labels.ply for an OBJ) and color (uint8 (N, H, W, 3)). Poses as in dcre, or a
    Poses; rendered in parallel on the C++ thread pool without the GIL."""
    unknown = set(outputs) - {"depth", "instances", "color"}
    if unknown:
        raise ValueError(f"unknown outputs {sorted(unknown)} (depth, instances, color)")
    values, width, height = _camera(intrinsics, image_size)
    rows = _pose_rows(poses, convention)
    return _core.render(pathlib.Path(mesh), _path(labels), rows, values, width, height,
                        "depth" in outputs, "instances" in outputs, "color" in outputs, near_m,
                        far_m, jobs)


def _scored_folder(score, out: Optional[PathLike]) -> dict:
    if out is not None:
        score(pathlib.Path(out))
        return json.loads((pathlib.Path(out) / "summary.json").read_text())
    with tempfile.TemporaryDirectory(prefix="rio10-") as folder:
        score(pathlib.Path(folder))
        return json.loads((pathlib.Path(folder) / "summary.json").read_text())


def retrieval(*, objects: PathLike, relationships: PathLike,
              annotations: Optional[PathLike] = None, frames: Optional[PathLike] = None,
              queries: str = "rescans", similarity: str = "jaccard", parts: str = "graph",
              min_pixels: int = 1, out: Optional[PathLike] = None) -> dict:
    """Scene retrieval top-1/3/5, as `rio10 retrieval`: returns its summary.json as a dict
    (and writes the folder to ``out`` when given)."""
    return _scored_folder(lambda folder: _core.score_retrieval(
        pathlib.Path(objects), pathlib.Path(relationships), _path(annotations), _path(frames),
        queries, similarity, parts, min_pixels, folder), out)


def objects(*, annotations: PathLike, predictions: PathLike, objects: Optional[PathLike] = None,
            centers: Optional[PathLike] = None, data: Optional[PathLike] = None,
            categories: Optional[PathLike] = None, type: Optional[str] = None,
            out: Optional[PathLike] = None) -> dict:
    """Object instance re-localization recall, as `rio10 objects`: returns its summary.json as
    a dict (and writes the folder to ``out`` when given)."""
    return _scored_folder(lambda folder: _core.score_objects(
        pathlib.Path(annotations), pathlib.Path(predictions), _path(objects), _path(centers),
        _path(data), _path(categories), type, folder), out)


from .plot import latex_row, latex_table  # noqa: E402  (plot uses nothing above)
from . import plot  # noqa: E402
