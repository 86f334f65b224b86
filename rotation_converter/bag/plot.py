# Copyright 2026 rotation_converter maintainers
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""
The --plot picture: a row per topic, a panel per Euler angle, a line per series (TF frame).

Every row shares the time axis (receive time since the first sample) and
each panel has its own angle scale, so that small roll and pitch are not
flattened by a yaw that turns.  A topic with several series (a TFMessage
topic's child frames, a ``[*]`` path's elements) draws one colored line per
series, named in the row's legend.  A series with few samples, and any
sample without a drawn neighbour (one message on /tf_static, a sample between
rejected ones), is drawn with a marker, so nothing is invisible.
Gimbal-lock samples are marked with a black x on the middle angle.  With
--covariance, each angle gets a +-1 sigma band (capped at half a turn, so
an unbounded one, inf at gimbal lock, shows as +-180 degrees; no band where
not available).

The picture stays readable and bounded: at most PLOT_MAX_TOPICS rows and
PLOT_MAX_SERIES lines per row; what is left out is named under the picture
and in ``notes``.  Memory stays bounded: each series keeps at most
PLOT_MAX_POINTS evenly spaced samples (1 in 2, 4, ... once it is long,
said in the row title) and at most PLOT_MAX_LOCK_MARKS gimbal-lock samples.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Optional, Sequence

import numpy as np

from .conversion import Converted
from .outputs import Needs, RawMessages
from .reading import NANOSECONDS_PER_SECOND, SeriesKey
from ..files.atomic import AtomicFile
from ..files.errors import BagError
from ..messages.vocabulary import angle_unit

__all__ = ['PLOT_MAX_SERIES', 'PLOT_MAX_TOPICS', 'PlotOutput']

PLOT_MAX_POINTS = 20000
PLOT_MAX_LOCK_MARKS = 2000
PLOT_MAX_TOPICS = 8  # rows
PLOT_MAX_SERIES = 10  # lines per row, one color each (matplotlib's tab10)
FEW_SAMPLES = 50  # a series with at most this many samples draws a marker on each
NAMES_IN_NOTE = 6  # left-out names listed before '...'
ROW_HEIGHT_INCHES = 2.4
FIGURE_WIDTH_INCHES = 15.0
NOTE_HEIGHT_INCHES = 0.6
DPI = 100
SERIES_COLORS = tuple(f'C{index}' for index in range(PLOT_MAX_SERIES))
LINE_WIDTH = 0.9
MARKER_SIZE = 4.0
LOCK_MARKER_SIZE = 7.0
BAND_ALPHA = 0.25
HALF_TURN_DEGREES = 180.0
MIN_SPAN_RADIANS = 1e-9  # the least height of a panel's angle axis
EULER_ANGLES = 3


@dataclass
class _Trace:
    """The kept samples of one series: receive times (ns), Euler angles, gimbal-lock samples."""

    topic: str
    type_name: str
    label: Optional[str]
    stride: int = 1
    seen: int = 0
    times: list[np.ndarray] = field(default_factory=list)
    angles: list[np.ndarray] = field(default_factory=list)
    kept: int = 0
    lock_times: list[np.ndarray] = field(default_factory=list)
    lock_angles: list[np.ndarray] = field(default_factory=list)
    locks: int = 0
    stds: list[np.ndarray] = field(default_factory=list)

    def add(
        self,
        times: np.ndarray,
        angles: np.ndarray,
        locked: np.ndarray,
        std: np.ndarray | None = None,
    ) -> None:
        index = np.arange(self.seen, self.seen + len(times))
        self.seen += len(times)
        take = index % self.stride == 0
        self.times.append(times[take])
        self.angles.append(angles[take])
        if std is not None:
            self.stds.append(std[take])
        self.kept += int(take.sum())
        if self.kept > PLOT_MAX_POINTS:
            self._thin()
        room = PLOT_MAX_LOCK_MARKS - self.locks
        if room > 0 and locked.any():
            at = np.flatnonzero(locked)[:room]
            self.lock_times.append(times[at])
            self.lock_angles.append(angles[at])
            self.locks += len(at)

    def _thin(self) -> None:
        """Keep every other sample: the stride doubles."""
        times, angles = np.concatenate(self.times), np.concatenate(self.angles)
        self.stride *= 2
        self.times, self.angles = [times[::2]], [angles[::2]]
        if self.stds:
            self.stds = [np.concatenate(self.stds)[::2]]
        self.kept = len(self.times[0])


def _series_label(key: SeriesKey, child_frame: Optional[str], topic: str) -> Optional[str]:
    """How a series is named in its row's legend: the child frame, the element ('[2]'), or None."""
    if child_frame is not None:
        return child_frame
    if isinstance(key, str) and key != topic:
        return key.removeprefix(topic) or key
    return None


def _names(names: Sequence[str]) -> str:
    shown = ', '.join(names[:NAMES_IN_NOTE])
    return shown + (
        f' and {len(names) - NAMES_IN_NOTE} more' if len(names) > NAMES_IN_NOTE else ''
    )


def _widen(axes: Any, span: float) -> None:
    """Give a panel at least ``span`` of height: rounding noise is not drawn as a signal."""
    low, high = axes.get_ylim()
    if high - low < span:
        middle = (low + high) / 2
        axes.set_ylim(middle - span / 2, middle + span / 2)


def _isolated(values: np.ndarray) -> np.ndarray:
    """Find finite samples whose neighbours are both missing: a line alone would not show them."""
    finite = np.isfinite(values)
    before = np.concatenate(([False], finite[:-1]))
    after = np.concatenate((finite[1:], [False]))
    return finite & ~before & ~after


class PlotOutput:
    """Collects Euler angles per series while the bag is read, then draws the PNG."""

    needs = Needs(euler=True)

    def __init__(
        self,
        path: Path,
        angle_names: Sequence[str],
        degrees: bool,
        axes: str,
        covariance: bool = False,
    ) -> None:
        self.path = path
        self.target = AtomicFile(path)
        self.covariance = covariance
        self.angle_names = tuple(angle_names)
        self.degrees = degrees
        self.axes = axes
        self.traces: dict[SeriesKey, _Trace] = {}
        self.start_ns: int | None = None
        self.notes: list[str] = []

    def create(self) -> None:
        """Check early that the file can be written."""
        self.target.create()

    def describe(self) -> str:
        """Return the path."""
        return str(self.path)

    def write(self, raw: RawMessages, converted: Sequence[Converted]) -> None:
        """Keep (a bounded sample of) one chunk of every series."""
        for item in converted:
            self.add(item)

    def add(self, converted: Converted) -> None:
        """Keep (a bounded sample of) one chunk of one series."""
        rows = converted.rows
        if len(rows.receive_ns) == 0:
            return
        first = int(rows.receive_ns[0])
        self.start_ns = first if self.start_ns is None else min(self.start_ns, first)
        std = converted.std if self.covariance else None
        trace = self.traces.get(rows.key)
        if trace is None:
            topic = rows.source.topic
            trace = self.traces[rows.key] = _Trace(
                topic, rows.source.type_name, _series_label(rows.key, rows.child_frame, topic)
            )
        trace.add(rows.receive_ns, converted.euler, converted.gimbal_lock, std)

    def _layout(self) -> tuple[list[tuple[str, list[_Trace]]], list[str]]:
        """Choose the rows to draw (topic, its series), with notes on what is left out."""
        by_topic: dict[str, list[_Trace]] = {}
        for trace in self.traces.values():
            by_topic.setdefault(trace.topic, []).append(trace)
        topics = sorted(by_topic)
        notes = []
        if len(topics) > PLOT_MAX_TOPICS:
            notes.append(
                f'{len(topics) - PLOT_MAX_TOPICS} of {len(topics)} topics '
                f'(at most {PLOT_MAX_TOPICS} are drawn; choose with --topics): '
                + _names(topics[PLOT_MAX_TOPICS:])
            )
        rows = []
        for topic in topics[:PLOT_MAX_TOPICS]:
            traces = by_topic[topic]
            if len(traces) > PLOT_MAX_SERIES:
                left = [trace.label or '' for trace in traces[PLOT_MAX_SERIES:]]
                notes.append(
                    f'{topic}: {len(left)} of {len(traces)} series '
                    f'(at most {PLOT_MAX_SERIES} a topic are drawn): {_names(left)}'
                )
            rows.append((topic, traces[:PLOT_MAX_SERIES]))
        return rows, notes

    def figure(self) -> Any:
        """Draw the picture and return the matplotlib Figure (also sets ``notes``)."""
        import matplotlib

        matplotlib.use('Agg')
        from matplotlib.figure import Figure
        from matplotlib.patches import Patch

        rows, self.notes = self._layout()
        height = ROW_HEIGHT_INCHES * max(1, len(rows)) + NOTE_HEIGHT_INCHES
        figure = Figure(figsize=(FIGURE_WIDTH_INCHES, height), dpi=DPI, layout='constrained')
        if not rows:
            axes = figure.add_subplot()
            axes.text(0.5, 0.5, 'no orientation to plot', ha='center', va='center')
            axes.set_axis_off()
            return figure
        grid = figure.subplots(len(rows), EULER_ANGLES, squeeze=False, sharex=True)
        unit = angle_unit(self.degrees)
        cap = HALF_TURN_DEGREES if self.degrees else np.pi
        start = self.start_ns or 0
        for row, (topic, traces) in zip(grid, rows):
            stride = max(trace.stride for trace in traces)
            details = [traces[0].type_name]
            if len(traces) > 1:
                details.append(f'{len(traces)} series')
            if stride > 1:
                details.append(f'1 in {stride} samples drawn')
            # Over the middle panel: the left one's corner may hold its axis offset (1e-5).
            row[1].set_title(f'{topic}  ({", ".join(details)})', fontsize=10, fontweight='bold')
            for column, axes in enumerate(row):
                axes.set_ylabel(f'{self.angle_names[column]} [{unit}]')
                axes.grid(True, alpha=0.3)
            for trace, color in zip(traces, SERIES_COLORS):
                self._draw(row, trace, color, start, cap)
            for axes in row:
                _widen(axes, MIN_SPAN_RADIANS * (cap / np.pi))
            handles, labels = row[0].get_legend_handles_labels()
            if self.covariance and any(trace.stds for trace in traces):
                handles.append(Patch(color='0.5', alpha=2 * BAND_ALPHA))
                labels.append(r'$\pm1\sigma$')
            if any(trace.locks for trace in traces):
                (mark,) = row[1].plot([], [], 'kx', markersize=LOCK_MARKER_SIZE)
                handles.append(mark)
                labels.append('gimbal lock')
            if labels:
                row[-1].legend(
                    handles,
                    labels,
                    loc='upper left',
                    bbox_to_anchor=(1.01, 1.0),
                    fontsize=8,
                    frameon=False,
                    borderaxespad=0.0,
                )
        for axes in grid[-1]:
            axes.set_xlabel('receive time since the first sample [s]')
        figure.suptitle(
            f'Euler angles ({self.axes}, {unit}) per topic', fontsize=11, x=0.01, ha='left'
        )
        if self.notes:
            figure.supxlabel('Not drawn: ' + '; '.join(self.notes), fontsize=9, x=0.01, ha='left')
        return figure

    def _draw(self, row: Sequence[Any], trace: _Trace, color: str, start: int, cap: float) -> None:
        """Draw one series in a row: a line (markers where needed) per angle, band, lock marks."""
        times = (np.concatenate(trace.times) - start) / NANOSECONDS_PER_SECOND
        angles = np.concatenate(trace.angles)
        std = np.concatenate(trace.stds) if trace.stds else None
        few = len(times) <= FEW_SAMPLES
        for column, axes in enumerate(row):
            values = angles[:, column]
            axes.plot(
                times,
                values,
                color=color,
                linewidth=LINE_WIDTH,
                marker='o' if few else None,
                markersize=MARKER_SIZE,
                label=(trace.label if column == 0 else None),
            )
            alone = _isolated(values)
            if not few and alone.any():
                axes.plot(times[alone], values[alone], 'o', color=color, markersize=MARKER_SIZE)
            if std is not None:
                sigma = np.minimum(std[:, column], cap)
                shown = np.isfinite(sigma) & np.isfinite(values)
                axes.fill_between(
                    times,
                    values - sigma,
                    values + sigma,
                    where=shown,
                    color=color,
                    alpha=BAND_ALPHA,
                    linewidth=0,
                )
        if trace.locks:
            lock_times = (np.concatenate(trace.lock_times) - start) / NANOSECONDS_PER_SECOND
            lock_angles = np.concatenate(trace.lock_angles)
            row[1].plot(lock_times, lock_angles[:, 1], 'kx', markersize=LOCK_MARKER_SIZE)

    def finish(self) -> None:
        """Draw the picture and write the PNG to its temporary file (publish_all moves it)."""
        figure = self.figure()
        try:
            figure.savefig(self.target.stream, format='png', dpi=DPI)
        except OSError as exc:
            raise BagError(
                str(self.target.final), f'cannot write ({exc.strerror or exc})'
            ) from None
        self.target.finish()

    def discard(self) -> None:
        """Remove the temporary file."""
        self.target.discard()
