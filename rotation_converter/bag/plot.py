"""The --plot picture: one panel per series, its three Euler angles over time, gimbal-lock samples marked.

With --covariance, each angle gets a +-1 sigma band (its standard deviation,
capped at half a turn so that an unbounded one, inf at gimbal lock, shows as
+-180 degrees instead of stretching the axis; no band where not available).

Memory stays bounded: each series keeps at most PLOT_MAX_POINTS evenly spaced
samples (every 2nd, 4th, ... once it is long) and at most PLOT_MAX_LOCK_MARKS
gimbal-lock samples.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np

from .atomic import AtomicFile
from .conversion import Converted
from .reading import NANOSECONDS_PER_SECOND, SeriesKey

PLOT_MAX_POINTS = 20000
PLOT_MAX_LOCK_MARKS = 2000
PANEL_WIDTH_INCHES = 10.0
PANEL_HEIGHT_INCHES = 2.8
DPI = 100
ANGLE_COLORS = ('tab:red', 'tab:green', 'tab:blue')
BAND_ALPHA = 0.3
HALF_TURN_DEGREES = 180.0


@dataclass
class _Trace:
    """The kept samples of one series: receive times (ns), Euler angles, and gimbal-lock samples."""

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


class PlotOutput:
    """Collects Euler angles per series while the bag is read, then draws the PNG."""

    def __init__(
        self,
        path: Path,
        angle_names: Sequence[str],
        degrees: bool,
        axes: str,
        covariance: bool = False,
    ) -> None:
        self.file = AtomicFile(path)
        self.covariance = covariance
        self.angle_names = tuple(angle_names)
        self.degrees = degrees
        self.axes = axes
        self.traces: dict[SeriesKey, _Trace] = {}
        self.start_ns: int | None = None

    def open(self) -> None:
        """Check early that the file can be written."""
        self.file.open()

    def add(self, converted: Converted) -> None:
        """Keep (a bounded sample of) one chunk of one series."""
        rows = converted.rows
        if len(rows.receive_ns) == 0:
            return
        first = int(rows.receive_ns[0])
        self.start_ns = first if self.start_ns is None else min(self.start_ns, first)
        std = converted.std if self.covariance else None
        self.traces.setdefault(rows.key, _Trace()).add(
            rows.receive_ns, converted.euler, converted.gimbal_lock, std
        )

    def commit(self) -> None:
        """Draw the panels, write the PNG and rename it into place."""
        import matplotlib

        matplotlib.use('Agg')
        from matplotlib import pyplot
        from matplotlib.patches import Patch

        panels = max(1, len(self.traces))
        figure, axes_list = pyplot.subplots(
            panels,
            1,
            figsize=(PANEL_WIDTH_INCHES, PANEL_HEIGHT_INCHES * panels),
            squeeze=False,
            sharex=True,
        )
        unit = 'deg' if self.degrees else 'rad'
        cap = HALF_TURN_DEGREES if self.degrees else np.pi
        start = self.start_ns or 0
        for axes, (key, trace) in zip(axes_list[:, 0], self.traces.items()):
            title = key if isinstance(key, str) else f'{key[0]} ({key[1]})'
            times = (np.concatenate(trace.times) - start) / NANOSECONDS_PER_SECOND
            angles = np.concatenate(trace.angles)
            std = np.concatenate(trace.stds) if trace.stds else None
            for column, (name, color) in enumerate(zip(self.angle_names, ANGLE_COLORS)):
                axes.plot(times, angles[:, column], color=color, linewidth=0.8, label=name)
                if std is not None:
                    sigma = np.minimum(std[:, column], cap)
                    shown = np.isfinite(sigma) & np.isfinite(angles[:, column])
                    axes.fill_between(
                        times,
                        angles[:, column] - sigma,
                        angles[:, column] + sigma,
                        where=shown,
                        color=color,
                        alpha=BAND_ALPHA,
                        linewidth=0,
                    )
            if trace.locks:
                lock_times = (np.concatenate(trace.lock_times) - start) / NANOSECONDS_PER_SECOND
                lock_angles = np.concatenate(trace.lock_angles)
                axes.plot(lock_times, lock_angles[:, 1], 'kx', markersize=7, label='gimbal lock')
            axes.set_title(
                title + ('' if trace.stride == 1 else f'  (every {trace.stride}th sample)'),
                fontsize=10,
                loc='left',
            )
            axes.set_ylabel(f'{self.axes} [{unit}]')
            axes.grid(True, alpha=0.3)
            handles, labels = axes.get_legend_handles_labels()
            if std is not None:
                handles.append(Patch(color='0.5', alpha=2 * BAND_ALPHA))
                labels.append(r'$\pm1\sigma$')
            # Above the panel's right end, next to the title: never over the curves.
            axes.legend(
                handles,
                labels,
                loc='lower right',
                bbox_to_anchor=(1.0, 1.0),
                fontsize=8,
                ncol=5,
                frameon=False,
                borderaxespad=0.1,
            )
        axes_list[-1, 0].set_xlabel('receive time since the first sample [s]')
        figure.tight_layout()
        figure.savefig(self.file.stream, format='png', dpi=DPI)
        pyplot.close(figure)
        self.file.commit()

    def discard(self) -> None:
        """Remove the temporary file."""
        self.file.discard()
