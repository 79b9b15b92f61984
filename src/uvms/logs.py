"""Joint logs in, replays out: joint angles from CSV, Parquet or a ROS 2 bag; a replay's run files.

:func:`read_joint_log` reads the columns that hold the chosen joints' angles and turns them into
the model's coordinates, ``q_model = scale · q_log + offset`` per joint (a log's zero or sense may
differ from the model's: the Hinsdale pack's axis E is the model's ``axis_e − 3.07``).

- **CSV** (``.csv``) and **Parquet** (``.parquet``, ``.pq``): one row per sample, a time column
  (``time``, default ``t``) [s] and a column per joint, by the names given.
- **ROS 2 bags** (a bag folder with its ``metadata.yaml``, or its ``.db3``/``.mcap`` file) via the
  ``rosbags`` library, no ROS install: the ``sensor_msgs/msg/JointState`` messages on ``topic``
  (default: the only JointState topic); the "column" of a joint is its name in the message's
  ``name`` list, its angle the matching entry of ``position``; time is the header stamp [s]
  (``sec + nanosec·1e-9``), or the bag's receive time where the stamp is zero. A message that
  lacks one of the joints is a missing sample of it.

Every problem is one line naming the file, the column or the value, and the rule (a
``ValueError``): a file that is not there or not a log; a column not in it (with those that are);
time that does not increase; missing or non-finite angles (how many, where). See
:class:`uvms.simulation.joint_trajectory.JointTrajectory` for the spline made from them.

:func:`save_replay` writes a :class:`~uvms.simulation.prescribed.ReplayResult` as ``run.parquet``
(:meth:`~uvms.simulation.prescribed.ReplayResult.to_frame`, with ``run.json`` in its schema
metadata under ``uvms``) and ``run.json`` (the settings, the status, versions), each atomically
with its checksum record, as the other runs are (:func:`uvms.io.write_run_files`): a reader
(:func:`uvms.io.load_log`) refuses a damaged file or a log of another run in one line.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from uvms.atomic import json_safe
from uvms.io import write_run_files
from uvms.simulation.joint_trajectory import JointTrajectory, check_time
from uvms.simulation.prescribed import ReplayResult
from uvms.versions import versions

__all__ = ["JOINT_STATE", "JointLog", "describe_replay", "read_joint_log", "save_replay"]

Array = npt.NDArray[np.float64]

JOINT_STATE = "sensor_msgs/msg/JointState"
"""The ROS 2 message type a bag's joint log is read from."""

_TABLES = {".csv": "csv", ".parquet": "parquet", ".pq": "parquet"}
_BAG_FILES = (".db3", ".mcap")


@dataclass(frozen=True)
class JointLog:
    """Times [s] and the chosen joints' angles [rad or m] in the model's coordinates, as read."""

    path: Path
    t: Array = field(repr=False)
    angles: Mapping[str, Array] = field(repr=False)
    columns: Mapping[str, str]
    """Joint → the log's column (or the joint's name in a bag) it was read from."""

    def trajectory(self, smoothing: str | float = "smooth") -> JointTrajectory:
        """The :class:`JointTrajectory` of these samples (its checks name this file)."""
        try:
            return JointTrajectory.from_samples(self.t, self.angles, smoothing=smoothing)
        except ValueError as exc:
            raise ValueError(f"{self.path}: {exc}") from None


def _factors(
    name: str, values: Mapping[str, float] | None, joints: Mapping[str, str], default: float
) -> dict[str, float]:
    out = dict.fromkeys(joints, default)
    for j, x in (values or {}).items():
        if j not in joints:
            raise ValueError(f"{name}: joint {j!r} is not among the joints read ({', '.join(joints)})")
        if isinstance(x, bool) or not isinstance(x, int | float) or not math.isfinite(x):
            raise ValueError(f"{name}[{j!r}] = {x!r}: must be a finite number")
        if name == "scale" and x == 0:
            raise ValueError(f"scale[{j!r}] = 0: must not be zero")
        out[j] = float(x)
    return out


def read_joint_log(
    path: str | Path,
    joints: Mapping[str, str],
    *,
    time: str = "t",
    offset: Mapping[str, float] | None = None,
    scale: Mapping[str, float] | None = None,
    topic: str | None = None,
) -> JointLog:
    """Read the joints' angles from the log at ``path``.

    Parameters
    ----------
    path
        A ``.csv`` or ``.parquet`` table, or a ROS 2 bag (folder, ``.db3`` or ``.mcap``).
    joints
        Model joint name → the log's column (a bag: the joint's name in the JointState messages).
    time
        The time column [s] (tables only; a bag's time is the header stamp).
    offset, scale
        Per joint, ``q_model = scale · q_log + offset`` [rad or m]; default 0 and 1.
    topic
        A bag's JointState topic; default the only one.
    """
    p = Path(path)
    if not isinstance(joints, Mapping) or not joints:
        raise ValueError(f"joints = {joints!r}: name at least one joint and its column")
    off = _factors("offset", offset, joints, 0.0)
    sc = _factors("scale", scale, joints, 1.0)
    if not p.exists():
        raise ValueError(f"{p}: no such file or folder")
    kind = _TABLES.get(p.suffix.lower())
    if kind is not None:
        t, raw = _read_table(p, kind, joints, time)
    elif p.is_dir() or p.suffix.lower() in _BAG_FILES:
        t, raw = _read_bag(p, joints, topic)
    else:
        raise ValueError(
            f"{p}: not a joint log; give a .csv or .parquet table or a ROS 2 bag (folder, .db3 or .mcap)"
        )
    try:
        tv = check_time(t, f"{p}: column {time!r}" if kind is not None else f"{p}: header stamps")
    except ValueError as exc:
        raise ValueError(str(exc)) from None
    angles: dict[str, Array] = {}
    for j, col in joints.items():
        q = raw[j]
        bad = np.flatnonzero(~np.isfinite(q))
        if bad.size:
            raise ValueError(
                f"{p}: column {col!r} (joint {j!r}): {bad.size} missing or not finite angles at rows "
                f"{_rows(bad)} (t = {tv[bad[0]]:.6g} s first); a replay needs every angle: "
                "fill or cut the log"
            )
        angles[j] = sc[j] * q + off[j]
    return JointLog(p, tv, angles, dict(joints))


def _rows(idx: npt.NDArray[np.intp]) -> str:
    runs: list[list[int]] = []
    for i in idx.tolist():
        if runs and i == runs[-1][1] + 1:
            runs[-1][1] = i
        else:
            runs.append([i, i])
    text = ", ".join(f"{a}" if a == b else f"{a}-{b}" for a, b in runs[:3])
    return text + (f" and {len(runs) - 3} more" if len(runs) > 3 else "")


def _read_table(p: Path, kind: str, joints: Mapping[str, str], time: str) -> tuple[Array, dict[str, Array]]:
    import pandas as pd

    try:
        df = pd.read_csv(p) if kind == "csv" else pd.read_parquet(p)
    except Exception as exc:  # pandas and pyarrow raise many kinds; say which file
        raise ValueError(
            f"{p}: cannot be read as {kind} ({type(exc).__name__}: {exc})".splitlines()[0]
        ) from None
    have = [str(c) for c in df.columns]
    for col in (time, *joints.values()):
        if col not in df.columns:
            raise ValueError(f"{p}: no column {col!r}; columns: {', '.join(have)}")
    out: dict[str, Array] = {}
    for j, col in joints.items():
        values = pd.to_numeric(df[col], errors="coerce")
        out[j] = values.to_numpy(dtype=np.float64, na_value=np.nan)
    t = pd.to_numeric(df[time], errors="coerce").to_numpy(dtype=np.float64, na_value=np.nan)
    return t, out


def _bag_root(p: Path) -> Path:
    return p if p.is_dir() else p.parent


def _read_bag(p: Path, joints: Mapping[str, str], topic: str | None) -> tuple[Array, dict[str, Array]]:
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    root = _bag_root(p)
    try:
        reader = AnyReader([root], default_typestore=get_typestore(Stores.ROS2_HUMBLE))
        reader.open()
    except Exception as exc:  # rosbags' own errors: say which file
        raise ValueError(
            f"{p}: cannot be read as a ROS 2 bag ({type(exc).__name__}: {exc})".splitlines()[0]
        ) from None
    try:
        states = sorted({c.topic for c in reader.connections if c.msgtype == JOINT_STATE})
        if topic is None:
            if len(states) != 1:
                topics = ", ".join(sorted({f"{c.topic} ({c.msgtype})" for c in reader.connections})) or "none"
                raise ValueError(
                    f"{p}: {len(states)} {JOINT_STATE} topics; name one with --topic (topics: {topics})"
                )
            topic = states[0]
        elif topic not in states:
            topics = ", ".join(sorted({f"{c.topic} ({c.msgtype})" for c in reader.connections})) or "none"
            raise ValueError(f"{p}: no {JOINT_STATE} topic {topic!r}; topics: {topics}")
        conns = [c for c in reader.connections if c.topic == topic]
        times: list[float] = []
        cols: dict[str, list[float]] = {j: [] for j in joints}
        seen: set[str] = set()
        for conn, stamp, raw in reader.messages(connections=conns):
            msg: Any = reader.deserialize(raw, conn.msgtype)
            hs = msg.header.stamp
            t = hs.sec + hs.nanosec * 1e-9
            times.append(t if t != 0.0 else stamp * 1e-9)
            index = {str(n): i for i, n in enumerate(msg.name)}
            seen.update(index)
            pos = msg.position
            for j, name in joints.items():
                i = index.get(name)
                cols[j].append(float(pos[i]) if i is not None and i < len(pos) else math.nan)
    finally:
        reader.close()
    if not times:
        raise ValueError(f"{p}: topic {topic!r} holds no messages")
    for name in joints.values():
        if name not in seen:
            raise ValueError(
                f"{p}: topic {topic!r}: no joint {name!r} in its messages; joints: {', '.join(sorted(seen))}"
            )
    return np.array(times), {j: np.array(v) for j, v in cols.items()}


def describe_replay(result: ReplayResult, source: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """Everything about a replay but its log, in plain types (``source``: where the log came from)."""
    tau = {
        j: float(np.abs(result.tau_joint[:, i]).max()) if result.t.size else None
        for i, j in enumerate(result.joints)
    }
    info: dict[str, Any] = json_safe(
        {
            "kind": "replay",
            "model": result.spec.name,
            "source": dict(source or {}),
            "settings": dict(result.settings),
            "status": result.status,
            "t_end": result.t_end,
            "joints": list(result.joints),
            "held": list(result.held),
            "max_speed_ratio": result.max_speed_ratio,
            "max_abs_tau": tau,
            "versions": versions(),
        }
    )
    return info


def save_replay(result: ReplayResult, directory: str | Path, source: Mapping[str, Any] | None = None) -> Path:
    """Write ``run.parquet`` (the log) and ``run.json`` (:func:`describe_replay`) into ``directory``."""
    import json

    import pyarrow as pa

    folder = Path(directory)
    folder.mkdir(parents=True, exist_ok=True)
    info = describe_replay(result, source)
    table = pa.Table.from_pandas(result.to_frame(), preserve_index=False)
    table = table.replace_schema_metadata(
        {**(table.schema.metadata or {}), b"uvms": json.dumps(info).encode()}
    )
    write_run_files(folder, table, info)  # each with its checksum record, tied to the run
    return folder
