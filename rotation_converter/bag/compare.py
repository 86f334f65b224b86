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
Two orientation sources of one recording, read and compared: ``compare_bag``.

A source is ``TOPIC`` or ``TOPIC:PATH``: any topic the bag tool reads, the
rotation found by introspection or at the field path PATH.  On a topic whose
orientations are per element and keyed by child frame (TFMessage: /tf,
/tf_static), the part after the colon is the child frame: ``/tf:base_link``.
Time: the header stamp; a source without a header, or whose header stamps are
all zero, is paired by the bag's receive time.  The math is
core.compare_orientations.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
import math
from os import PathLike
from pathlib import Path
from typing import Any, Optional, Union

import numpy as np

from .conversion import Converted, Converter, Options
from .inputs import describe_inputs, open_inputs
from .pipeline import convert_bag
from .reading import NANOSECONDS_PER_SECOND, SeriesKey
from .selection import parse_fields, select_topics
from .. import core
from ..files.errors import BagError
from ..messages.fieldpaths import FieldPathError
from ..messages.vocabulary import FIELD_SEPARATOR, split_topic_path

__all__ = ['BagComparison', 'Source', 'compare_bag', 'format_angle', 'parse_source']

HEADER_STAMP, RECEIVE_TIME = 'header_stamp', 'receive_time'
# Beyond this spread (degrees) no constant rotation explains the difference: the summary says so.
LARGE_SPREAD_DEG = 5.0
# How the bag tool's errors name its field paths (the parameter ``fields``).
FIELD_OPTION = 'fields '
PathArg = Union[str, PathLike]


@dataclass(frozen=True)
class Source:
    """
    One side of a comparison as read: where it came from and its samples.

    ``spec``: as given (TOPIC[:PATH]); ``child_frame``: the TF child frame, if
    any; ``clock``: HEADER_STAMP or RECEIVE_TIME (what ``stamp_ns`` holds);
    ``quat`` (N, 4) canonical unit quaternions, NaN rows for invalid samples;
    ``covariance`` (N, 9) rad^2 as stored, or None.
    """

    spec: str
    topic: str
    child_frame: Optional[str]
    type_name: str
    field_path: str
    clock: str
    stamp_ns: np.ndarray
    quat: np.ndarray
    covariance: Optional[np.ndarray] = None


@dataclass(frozen=True)
class BagComparison:
    """
    A comparison of one recording: the inputs, both sources, the core's Comparison.

    ``origin_ns``: the stamp (ns) that the Comparison's times (seconds)
    count from.
    """

    inputs: list[str]
    reference: Source
    estimate: Source
    comparison: core.Comparison
    origin_ns: int

    def pair_stamps_ns(self) -> tuple[np.ndarray, np.ndarray]:
        """Return the pairs' reference and estimate stamps as exact int64 nanoseconds."""
        return tuple(
            np.rint(t * NANOSECONDS_PER_SECOND).astype(np.int64) + self.origin_ns
            for t in (self.comparison.t_ref, self.comparison.t_est)
        )

    def as_dict(self) -> dict[str, Any]:
        """Return the summary (core.Comparison.as_dict) with the bag and the sources."""
        summary = {'bag': ', '.join(self.inputs)}
        for name, source in (('reference', self.reference), ('estimate', self.estimate)):
            summary[name] = {
                'source': source.spec,
                'topic': source.topic,
                'child_frame': source.child_frame,
                'type': source.type_name,
                'field_path': source.field_path,
                'time': source.clock,
                'samples': len(source.stamp_ns),
            }
        summary.update(self.comparison.as_dict())
        return summary

    def summary_text(self) -> str:
        """Return the human summary: the offset, its spread, the residual and the drift."""
        c = self.comparison
        names = c.angle_names

        def angle(value: float, sign: str = '') -> str:
            return format_angle(value, c.degrees, sign)

        rotated = ', '.join(f'{n} {angle(v)}' for n, v in zip(names, c.offset.euler.tolist()))
        drifts = ', '.join(f'{n} {angle(c.drift[n], "+")}' for n in names)
        lines = [
            f'estimate = reference rotated by {rotated} {c.unit} '
            f'(spread {angle(c.offset.spread)} {c.unit}); '
            f'residual rmse {angle(c.residual["angle"].rmse)} {c.unit}; '
            + (
                f'yaw drift {angle(c.drift["yaw"], "+")} {c.unit}/min'
                if 'yaw' in c.drift
                else f'drift {drifts} {c.unit}/min'
            ),
            f'{c.pairs} pairs ({"interpolated" if c.interpolate else "nearest"}, '
            f'max gap {c.max_gap:g} s) of {self.reference.spec} (reference, '
            f'{len(self.reference.stamp_ns)} samples) and {self.estimate.spec} (estimate, '
            f'{len(self.estimate.stamp_ns)} samples); '
            f'raw angle rmse {angle(c.raw.rmse)} {c.unit}; drift per minute: {drifts} {c.unit}',
        ]
        unpaired = _unpaired_text(c.unpaired)
        if unpaired:
            lines.append(f'unpaired: {unpaired}')
        spread_deg = c.offset.spread if c.degrees else math.degrees(c.offset.spread)
        if spread_deg > LARGE_SPREAD_DEG:
            lines.append(
                f'note: the pairs spread by {angle(c.offset.spread)} {c.unit} around the offset: '
                'no constant rotation turns one source into the other (do both give the '
                'orientation in the same world frame?); the offset and the drift are averages'
            )
        if c.nees_stats is not None:
            lines.append(
                f'NEES mean {c.nees_stats.mean:.3g} over {int(np.isfinite(c.nees).sum())} pairs '
                'with both covariances (3 when the claimed uncertainty is honest)'
            )
        return '\n'.join(lines)


def format_angle(value: float, degrees: bool, sign: str = '') -> str:
    """Format an angle for people: 2 decimals in degrees, 4 in radians, no -0.00, no -180.00."""
    digits = 2 if degrees else 4
    half_turn = 180.0 if degrees else math.pi
    text = f'{value:{sign}.{digits}f}'
    if float(text) == 0.0:
        return f'{0.0:{sign}.{digits}f}'
    if f'{-value:.{digits}f}' == f'{half_turn:.{digits}f}':
        return f'{half_turn:{sign}.{digits}f}'  # -180.00 and 180.00 are one angle
    return text


def _unpaired_text(unpaired: dict[str, dict[str, int]]) -> str:
    parts = []
    for side, counts in unpaired.items():
        reasons = [f'{n} {reason.replace("_", " ")}' for reason, n in counts.items() if n]
        if reasons:
            parts.append(f'{side} {", ".join(reasons)}')
    return '; '.join(parts)


def parse_source(option: str, text: str) -> tuple[str, Optional[str]]:
    """Split TOPIC[:PATH] into (topic, path or None); BagError(option) when malformed."""
    try:
        return split_topic_path(text)
    except FieldPathError as exc:
        raise BagError(option, str(exc)) from None


@dataclass(frozen=True)
class _Wanted:
    option: str
    spec: str
    topic: str
    suffix: Optional[str]
    by_child_frame: bool  # the suffix (if any) names a child frame, not a field path

    @property
    def fields(self) -> dict[str, str]:
        return {} if self.suffix is None or self.by_child_frame else {self.topic: self.suffix}


def _wanted(paths: Sequence[Path], specs: Sequence[tuple[str, str]], vector_input: Any) -> list:
    """Check that each topic exists and carries an orientation; say how its suffix is read."""
    parsed = [(option, spec, *parse_source(option, spec)) for option, spec in specs]
    reader = open_inputs(paths)
    try:
        wanted = []
        for option, spec, topic, suffix in parsed:
            by_child_frame = False
            try:
                if suffix is None:
                    select_topics(reader, paths, [topic], vector_input)
                else:
                    by_child_frame = _per_child_frame(reader, paths, topic, vector_input)
                    if not by_child_frame:
                        fields = parse_fields({topic: suffix})
                        select_topics(reader, paths, [topic], vector_input, fields)
            except BagError as exc:
                problem = exc.problem
                if problem.startswith(FIELD_OPTION):  # the bag tool's option: say ours
                    problem = problem.split(': ', 1)[-1]
                raise BagError(f'{option} {spec}', problem) from None
            wanted.append(_Wanted(option, spec, topic, suffix, by_child_frame))
        return wanted
    finally:
        reader.close()


def _per_child_frame(reader: Any, paths: Sequence[Path], topic: str, vector_input: Any) -> bool:
    """Tell whether a topic's orientations are per element ([*], as in TFMessage) by type."""
    try:
        selection = select_topics(reader, paths, [topic], vector_input)
    except BagError:
        return False  # e.g. several orientations: the suffix is the field path that chooses
    return selection.sources[0].elementwise


def _read(
    paths: Sequence[Path], wanted: Sequence[_Wanted], options: Options
) -> dict[SeriesKey, list[Converted]]:
    parts: dict[SeriesKey, list[Converted]] = {}
    fields: dict[str, str] = {}
    for item in wanted:
        fields.update(item.fields)
    convert_bag(
        paths,
        options,
        topics=list(dict.fromkeys(item.topic for item in wanted)),
        fields=fields or None,
        sink=lambda item: parts.setdefault(item.rows.key, []).append(item),
    )
    return parts


def _pick(item: _Wanted, parts: dict[SeriesKey, list[Converted]], where: str) -> SeriesKey:
    """Return the key of the one series ``item`` names, or a BagError saying what to write."""
    # a key is the topic, '<topic>[<i>]' (an element) or (topic, child frame)
    keys = [key for key in parts if _key_topic(key) == item.topic]
    children = [key[1] for key in keys if not isinstance(key, str)]
    name = f'{item.option} {item.spec}'
    if item.by_child_frame and item.suffix is not None:
        if (item.topic, item.suffix) in parts:
            return (item.topic, item.suffix)
        known = ', '.join(sorted(children)) or 'none'
        raise BagError(
            where,
            f'{name}: no child frame {item.suffix!r} on {item.topic} (its child frames: {known})',
        )
    if not keys:
        raise BagError(where, f'{name}: topic {item.topic!r} has no message')
    if len(keys) > 1:
        if children:
            hint = f'choose a child frame as {item.topic}{FIELD_SEPARATOR}CHILD, one of: ' + (
                ', '.join(sorted(children))
            )
        else:
            hint = 'give a field path that names one orientation (a fixed index, not [*])'
        raise BagError(where, f'{name}: {len(keys)} series on {item.topic}; {hint}')
    return keys[0]


def _key_topic(key: SeriesKey) -> str:
    return key.split('[')[0] if isinstance(key, str) else key[0]


def _source(
    item: _Wanted, key: SeriesKey, pieces: list[Converted], converter: Converter
) -> Source:
    first = pieces[0].rows
    stamp = np.concatenate([piece.rows.stamp_ns for piece in pieces])
    clock = HEADER_STAMP
    if not first.stamped or not stamp.any():
        stamp = np.concatenate([piece.rows.receive_ns for piece in pieces])
        clock = RECEIVE_TIME
    if converter.options.to == 'quaternion':
        quat = np.concatenate([piece.values for piece in pieces])
    else:
        quat = np.concatenate([converter.quaternions(piece.rows) for piece in pieces])
    covariance = None
    if converter.options.covariance and first.covariance is not None:
        covariance = np.concatenate([piece.rows.covariance for piece in pieces])
    return Source(
        item.spec,
        item.topic,
        first.child_frame,
        first.source.type_name,
        first.source.path_text,
        clock,
        stamp,
        quat,
        covariance,
    )


def read_sources(
    inputs: Sequence[PathArg],
    reference: str,
    estimate: str,
    *,
    covariance: bool = False,
    normalize: bool = False,
    vector_input: Optional[str] = None,
) -> tuple[Source, Source]:
    """
    Read the reference and the estimate (TOPIC[:PATH] each) from one recording.

    One pass over the bag, or two when both name the same topic with
    different field paths.  ``covariance``: also read the rotational
    covariances (Imu, Odometry, PoseWithCovariance[Stamped]).  Raises
    BagError naming the option and the problem.
    """
    paths = [Path(p) for p in inputs]
    if not paths:
        raise BagError('BAG', 'no input bag given')
    where = describe_inputs(paths)
    wanted = _wanted(paths, [('--reference', reference), ('--estimate', estimate)], vector_input)
    options = Options(
        to='euler' if covariance else 'quaternion',
        normalize=normalize,
        vector_input=vector_input,
        covariance=covariance,
    )
    ref, est = wanted
    same_topic = ref.topic == est.topic
    if same_topic and ref.fields != est.fields:
        reads = [_read(paths, [ref], options), _read(paths, [est], options)]
    else:
        both = _read(paths, wanted, options)
        reads = [both, both]
    converter = Converter(options)
    sources = []
    for item, parts in zip(wanted, reads):
        key = _pick(item, parts, where)
        sources.append(_source(item, key, parts[key], converter))
    return sources[0], sources[1]


def compare_bag(
    inputs: Union[PathArg, Sequence[PathArg]],
    reference: str,
    estimate: str,
    *,
    max_gap: float = core.DEFAULT_MAX_GAP,
    interpolate: bool = False,
    axes: str = core.DEFAULT_AXES,
    degrees: bool = False,
    nees: bool = False,
    normalize: bool = False,
    vector_input: Optional[str] = None,
) -> BagComparison:
    """
    Compare two orientation sources of a recording (see core.compare_orientations).

    ``reference``, ``estimate``: TOPIC or TOPIC:PATH (on a TF topic
    TOPIC:CHILD_FRAME); ``nees``: also the normalized error, from both
    sources' rotational covariances (about the fixed axes).  Raises BagError
    for a bad bag, source or option, no overlap in time and no pair within
    max_gap, with one line naming the problem.
    """
    paths = [inputs] if isinstance(inputs, (str, PathLike)) else list(inputs)
    try:
        core.euler_convention(axes)
    except core.ConversionError as exc:
        raise BagError('--axes', str(exc)) from None
    ref, est = read_sources(
        paths, reference, estimate, covariance=nees, normalize=normalize, vector_input=vector_input
    )
    where = describe_inputs([Path(p) for p in paths])
    if nees:
        for option, source in (('--reference', ref), ('--estimate', est)):
            if source.covariance is None:
                raise BagError(
                    where,
                    f'--nees: {option} {source.spec} ({source.type_name}) carries no rotational '
                    'covariance (Imu, Odometry and PoseWithCovariance[Stamped] do)',
                )
    stamps = [s.stamp_ns for s in (ref, est) if len(s.stamp_ns)]
    origin = int(min(int(s.min()) for s in stamps)) if stamps else 0
    try:
        comparison = core.compare_orientations(
            (ref.stamp_ns - origin) / NANOSECONDS_PER_SECOND,
            ref.quat,
            (est.stamp_ns - origin) / NANOSECONDS_PER_SECOND,
            est.quat,
            max_gap=max_gap,
            interpolate=interpolate,
            axes=axes,
            degrees=degrees,
            cov_ref=ref.covariance,
            cov_est=est.covariance,
        )
    except core.ConversionError as exc:
        problem = str(exc).replace('max_gap', '--max-gap')
        raise BagError(where, f'{reference} against {estimate}: {problem}') from None
    return BagComparison([str(p) for p in paths], ref, est, comparison, origin)
