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
One pass over the bag: read chunks, convert them through the core, feed every output; Python API.

``convert_bag`` is what the command runs; ``read_orientations`` returns the
converted series as numpy arrays for post-processing in Python.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from datetime import datetime, timezone
from os import PathLike
from pathlib import Path
import time
from typing import Any, Mapping, Optional, Union
import warnings

import numpy as np

from .bag_output import BagOutput, check_out_bag, input_storage, STORAGES
from .conversion import (
    Converted,
    Converter,
    Options,
    std_columns,
    TARGETS,
    value_columns,
    VECTOR_INPUTS,
)
from .inputs import open_inputs
from .outputs import BagToolOutput
from .paths import check_paths, NamedPath
from .plot import PlotOutput
from .reading import (
    CHUNK_MESSAGES,
    iter_chunks,
    NANOSECONDS_PER_SECOND,
    SeriesKey,
    UNREAD,
    unread_topics,
)
from .selection import parse_fields, select_topics, Skipped, TopicSource
from .table_output import CsvOutput, ParquetOutput, table_layout
from .. import core
from ..files.atomic import publish_all
from ..files.errors import Named, ParameterError
from ..messages.vocabulary import angle_unit

__all__ = [
    'Series',
    'Summary',
    'Truncated',
    'UnreadMessagesWarning',
    'check_options',
    'convert_bag',
    'iso_utc',
    'read_orientations',
]


class UnreadMessagesWarning(UserWarning):
    """Fewer messages of a topic came from the bag than it counts: the series are not whole."""


PathArg = Union[str, PathLike]
ProgressCallback = Callable[[int, int], None]
FieldsArg = Union[Sequence[str], Mapping[str, str], None]  # 'TOPIC:PATH' strings, or {topic: path}


@dataclass(frozen=True)
class Series:
    """
    One converted series, as numpy arrays.

    A series is a topic, or one element of a [*] path (per child frame, or
    per index).
    ``receive_ns``: bag receive time; ``stamp_ns``: header stamp (the receive
    time for unstamped types, see ``stamped``), both int64 nanoseconds.
    ``values`` (N, len(columns)) in the requested representation (radians
    unless degrees); invalid samples are NaN rows (``bad``).  ``gimbal_lock``
    is set for Euler output.  ``field_path``: where the rotation was read;
    ``element``: the [*] indices of an index-keyed series.  With covariance:
    ``std`` (N, 3) and ``covariance`` (N, 3, 3) of the Euler angles in their
    units (squared), NaN when not available, inf variances at gimbal lock.
    """

    topic: str
    child_frame: Optional[str]
    type_name: str
    columns: tuple[str, ...]
    stamped: bool
    receive_ns: np.ndarray
    stamp_ns: np.ndarray
    frame_ids: np.ndarray
    values: np.ndarray
    bad: np.ndarray
    gimbal_lock: Optional[np.ndarray]
    field_path: str = ''
    element: Optional[tuple[int, ...]] = None
    std_columns: tuple[str, ...] = ()
    std: Optional[np.ndarray] = None
    covariance: Optional[np.ndarray] = None

    @property
    def stamps(self) -> np.ndarray:
        """Header stamps as float seconds (use stamp_ns for exact values)."""
        return self.stamp_ns / NANOSECONDS_PER_SECOND

    def to_dataframe(self) -> Any:
        """
        Return a pandas DataFrame: stamps, frame_id, value columns.

        Needs pandas, which is not a dependency.
        """
        try:
            import pandas
        except ImportError:
            raise ImportError('Series.to_dataframe needs pandas (pip install pandas)') from None
        data: dict[str, Any] = {
            'header_stamp': self.stamp_ns,
            'receive_time': self.receive_ns,
            'frame_id': self.frame_ids,
        }
        for column, name in enumerate(self.columns):
            data[name] = self.values[:, column]
        if self.std is not None:
            for column, name in enumerate(self.std_columns):
                data[name] = self.std[:, column]
        if self.gimbal_lock is not None:
            data['gimbal_lock'] = self.gimbal_lock
        frame = pandas.DataFrame(data)
        frame['header_stamp'] = pandas.to_datetime(frame['header_stamp'], unit='ns')
        frame['receive_time'] = pandas.to_datetime(frame['receive_time'], unit='ns')
        return frame


@dataclass(frozen=True)
class Truncated:
    """
    What a damaged recording (a truncated mcap) gave: every complete, CRC-checked part.

    ``messages``: messages of all topics recovered from the damaged files;
    ``last_receive_ns``: the receive time of the last one (None if none);
    ``files``/``problems``: the damaged files and what was wrong with each.
    """

    messages: int
    last_receive_ns: Optional[int]
    files: tuple[str, ...]
    problems: tuple[str, ...]

    @property
    def up_to(self) -> str:
        """Return the last receive time as ISO 8601 UTC, to the nanosecond ('' if none)."""
        return '' if self.last_receive_ns is None else iso_utc(self.last_receive_ns)

    def line(self) -> str:
        """Return the one line the command prints on stderr."""
        where = '; '.join(f'{f}: {p}' for f, p in zip(self.files, self.problems))
        up_to = self.up_to or 'none'
        return f'truncated: {self.messages} messages recovered, up to {up_to} ({where})'

    def record(self) -> dict[str, Any]:
        """Return it as the fleet's manifest stores it (JSON)."""
        return {
            'messages_recovered': self.messages,
            'up_to': self.up_to or None,
            'last_receive_ns': self.last_receive_ns,
            'files': list(self.files),
            'problems': list(self.problems),
        }


def iso_utc(ns: int) -> str:
    """Return nanoseconds since the epoch as ISO 8601 UTC: 2026-12-18T09:30:00.123456789Z."""
    seconds, fraction = divmod(ns, NANOSECONDS_PER_SECOND)
    moment = datetime.fromtimestamp(seconds, tz=timezone.utc)
    return f'{moment:%Y-%m-%dT%H:%M:%S}.{fraction:09d}Z'


def _truncated(truncations: Sequence[Any]) -> Optional[Truncated]:
    if not truncations:
        return None
    times = [t.last_receive_ns for t in truncations if t.last_receive_ns is not None]
    return Truncated(
        sum(t.messages_recovered for t in truncations),
        max(times) if times else None,
        tuple(t.file for t in truncations),
        tuple(t.problem for t in truncations),
    )


@dataclass
class Summary:
    """
    What a run did: series, counts, time taken, files written, what was not converted and why.

    ``not_converted``: topics left out of the default selection and topics
    whose messages could not (all) be read, each with its reason;
    ``notes``: what the command prints on stderr (a topic not read whole,
    a choice to make, what the plot leaves out, what the storage reader
    noticed); ``fast_messages``/``deserialized_messages``: messages decoded
    from their bytes / deserialized by rosbags; ``rosbags_reason``: why
    rosbags read the whole ROS 2 input ('' when the package's reader did, or
    for ROS 1); ``truncated``: what a damaged recording gave (None when whole).
    """

    inputs: list[str]
    series: list[SeriesKey] = field(default_factory=list)
    topics: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    not_converted: list[Skipped] = field(default_factory=list)
    covariances: int = 0
    messages_read: int = 0
    samples: int = 0
    rejected: int = 0
    gimbal_locks: int = 0
    seconds: float = 0.0
    outputs: list[str] = field(default_factory=list)
    fast_messages: int = 0
    deserialized_messages: int = 0
    rosbags_reason: str = ''
    truncated: Optional[Truncated] = None

    def paragraph(self, options: Options) -> str:
        """Return the one-paragraph summary the command prints."""
        names = sorted(set(self.topics))
        elements = len(self.series) - len(names)
        units = angle_unit(options.degrees, spelled_out=True)
        target = (
            f'euler {core.euler_convention(options.axes).name}'
            if options.to == 'euler'
            else options.to
        )
        text = (
            f'Read {self.messages_read} messages from {", ".join(self.inputs)} '
            f'in {self.seconds:.2f} s: '
            + (
                f'{len(names)} topic{"s" if len(names) != 1 else ""} ({", ".join(names)})'
                if names
                else 'no topic converted'
            )
            + (
                f', {len(self.series)} series (one per child frame or element)'
                if elements > 0
                else ''
            )
            + f'; {self.samples} samples converted to {target} '
            f'({units}{", unwrapped" if options.unwrap else ""}), '
            f'{self.rejected} rejected (NaN, Inf, zero or non-unit rotations, '
            'written as NaN rows), '
            f'{self.gimbal_locks} at gimbal lock'
            + (
                f', {self.covariances} with an Euler covariance '
                f'({options.covariance_interpretation} interpretation)'
                if options.covariance
                else ''
            )
            + '.'
        )
        text += (
            f' Decoded {self.fast_messages} messages by the fast decoder, '
            f'{self.deserialized_messages} by rosbags.'
        )
        if self.rosbags_reason:
            text += f' Read by rosbags: {self.rosbags_reason}.'
        if self.not_converted:
            text += f' Not converted: {not_converted_text(self.not_converted)}.'
        if self.outputs:
            text += f' Wrote {", ".join(self.outputs)}.'
        return text


def not_converted_text(skipped: Sequence[Skipped]) -> str:
    """'<reason>: /a, /b (type); <reason>: ...' in the order the reasons first appear."""
    by_reason: dict[str, list[str]] = {}
    for item in skipped:
        name = item.topic + (f' ({item.detail})' if item.detail else '')
        by_reason.setdefault(item.reason, []).append(name)
    return '; '.join(f'{reason}: {", ".join(names)}' for reason, names in by_reason.items())


def check_options(options: Options) -> None:
    """
    Raise ParameterError for a target, axes or vector input that does not exist.

    The error names the Options field at fault ('to', 'axes', ...).
    """
    if options.to not in TARGETS:
        raise ParameterError(
            'to', f'unknown representation {options.to!r}: expected one of {", ".join(TARGETS)}'
        )
    if options.vector_input is not None and options.vector_input not in VECTOR_INPUTS:
        raise ParameterError(
            'vector_input',
            f'expected one of {", ".join(VECTOR_INPUTS)}, got {options.vector_input!r}',
        )
    try:
        core.euler_convention(options.axes)
    except core.ConversionError as exc:
        raise ParameterError('axes', str(exc)) from None
    if options.covariance_interpretation not in core.INTERPRETATIONS:
        raise ParameterError(
            'covariance_interpretation',
            f'expected one of {", ".join(core.INTERPRETATIONS)}, '
            f'got {options.covariance_interpretation!r}',
        )
    if options.covariance and options.to != 'euler':
        raise ParameterError(
            'covariance',
            'standard deviations are of Euler angles: use ',
            Named('to', 'euler'),
            ', not ',
            Named('to', options.to),
        )


def convert_bag(
    inputs: Sequence[PathArg],
    options: Options = Options(),
    *,
    topics: Optional[Sequence[str]] = None,
    fields: FieldsArg = None,
    csv: Optional[PathArg] = None,
    parquet: Optional[PathArg] = None,
    out_bag: Optional[PathArg] = None,
    storage: Optional[str] = None,
    plot: Optional[PathArg] = None,
    sink: Optional[Callable[[Converted], None]] = None,
    chunk_sink: Optional[Callable[[Sequence[Converted]], None]] = None,
    progress: Optional[ProgressCallback] = None,
    chunk_messages: int = CHUNK_MESSAGES,
    allow_empty: bool = False,
) -> Summary:
    """
    Convert every selected series of the inputs (one recording) and write the outputs asked for.

    ``fields``: field paths of the rotation per topic ('TOPIC:PATH' strings
    or {topic: path}); other topics are introspected.  Raises BagError for bad
    input or output, before anything is written for an output that is (or
    lies inside) an input, for two outputs that are one file and for an input
    given twice.  The outputs appear together, only when every one of them is
    complete.  With ``out_bag``, a bag without any orientation is copied; with
    ``allow_empty``, such a bag converts to no series instead of a BagError.
    ``sink`` receives each converted piece of a series, ``chunk_sink`` the
    pieces of every series of one chunk together.
    """
    started = time.perf_counter()
    paths = _checked_paths(inputs, options, storage, csv, parquet, out_bag, plot)
    summary = Summary([str(p) for p in paths])
    field_paths = parse_fields(fields)
    reader = open_inputs(paths)
    outputs: list[BagToolOutput] = []
    try:
        if out_bag is not None:
            check_out_bag(Path(out_bag), reader.is2, storage)
        selection = select_topics(
            reader,
            paths,
            topics,
            options.vector_input,
            field_paths,
            allow_none=out_bag is not None or allow_empty,
        )
        plot_out = None
        for output in _outputs(paths, reader, options, csv, parquet, out_bag, storage, plot):
            outputs.append(output)
            output.create()
            plot_out = output if isinstance(output, PlotOutput) else plot_out
        copy_all = any(output.needs.raw for output in outputs)
        read = _convert_chunks(
            reader,
            paths,
            selection.sources,
            options,
            outputs,
            summary,
            _Sinks(sink, chunk_sink, progress),
            chunk_messages,
        )
        for output in outputs:
            output.finish()
        publish_all([output.target for output in outputs])
        summary.truncated = _truncated(reader.truncations)
        # A truncated recording holds fewer messages than its metadata counts: the truncation
        # line says how many came.
        unread = unread_topics(
            reader,
            paths,
            read,
            []
            if summary.truncated is not None
            else [c.topic for c in reader.connections]
            if copy_all
            else {source.topic for source in selection.sources},
        )
        summary.not_converted = [*selection.skipped, *unread]
        summary.notes = [
            *reader.notes,
            *selection.notes,
            *(f'{item.topic}: {item.detail}' for item in unread),
        ]
        summary.rosbags_reason = reader.rosbags_reason
        if not selection.sources and out_bag is not None:
            summary.notes.append(
                'no topic carries an orientation (a geometry_msgs/Quaternion field, or '
                'Vector3(Stamped) with --vector-input): the output bag is a copy of the input'
            )
        if plot_out is not None:
            summary.notes.extend(f'--plot {plot}: not drawn: {note}' for note in plot_out.notes)
        summary.outputs.extend(output.describe() for output in outputs)
    except BaseException:
        for output in outputs:
            output.discard()
        raise
    finally:
        reader.close()
    summary.seconds = time.perf_counter() - started
    return summary


def _checked_paths(
    inputs: Sequence[PathArg],
    options: Options,
    storage: Optional[str],
    csv: Optional[PathArg],
    parquet: Optional[PathArg],
    out_bag: Optional[PathArg],
    plot: Optional[PathArg],
) -> list[Path]:
    """Check the options and every path before anything is opened; return the input paths."""
    check_options(options)
    paths = [Path(p) for p in inputs]
    if not paths:
        raise ParameterError('inputs', 'no input bag given')
    if storage is not None and storage not in STORAGES:
        raise ParameterError('storage', f'expected one of {", ".join(STORAGES)}, got {storage!r}')
    check_paths(
        paths,
        [
            NamedPath(parameter, Path(path))
            for parameter, path in (
                ('csv', csv),
                ('parquet', parquet),
                ('out_bag', out_bag),
                ('plot', plot),
            )
            if path is not None
        ],
    )
    return paths


def _outputs(
    paths: Sequence[Path],
    reader: Any,
    options: Options,
    csv: Optional[PathArg],
    parquet: Optional[PathArg],
    out_bag: Optional[PathArg],
    storage: Optional[str],
    plot: Optional[PathArg],
) -> Iterator[BagToolOutput]:
    """Yield the outputs asked for, not created yet, in the order of the summary."""
    if csv is not None:
        yield CsvOutput(Path(csv), table_layout(options))
    if parquet is not None:
        yield ParquetOutput(Path(parquet), table_layout(options))
    if out_bag is not None:
        yield BagOutput(Path(out_bag), storage or input_storage(paths), reader, options)
    if plot is not None:
        yield PlotOutput(
            Path(plot),
            core.euler_angle_names(options.axes),
            options.degrees,
            core.euler_convention(options.axes).name,
            options.covariance,
        )


@dataclass(frozen=True)
class _Sinks:
    """Who else gets the converted chunks: per piece, per chunk, and the progress."""

    piece: Optional[Callable[[Converted], None]] = None
    chunk: Optional[Callable[[Sequence[Converted]], None]] = None
    progress: Optional[ProgressCallback] = None


def _convert_chunks(
    reader: Any,
    paths: Sequence[Path],
    sources: Sequence[TopicSource],
    options: Options,
    outputs: Sequence[BagToolOutput],
    summary: Summary,
    sinks: _Sinks,
    chunk_messages: int,
) -> Counter[str]:
    """Read, convert and write every chunk; count into ``summary``; return messages per topic."""
    copy_all = any(output.needs.raw for output in outputs)
    want_euler = any(output.needs.euler for output in outputs)
    want_axis_angle = any(output.needs.axis_angle for output in outputs)
    selected = {source.topic for source in sources}
    total = sum(c.msgcount for c in reader.connections if copy_all or c.topic in selected)
    # (the storage reader has no count for a topic without one in the metadata: 0)
    converter = Converter(options)
    seen: dict[SeriesKey, str] = {}
    read: Counter[str] = Counter()
    chunks = iter_chunks(
        reader,
        paths,
        sources,
        copy_all=copy_all,
        chunk_messages=chunk_messages,
        covariance=options.covariance,
    )
    for chunk in chunks:
        converted = [
            converter.convert(rows, want_euler=want_euler, want_axis_angle=want_axis_angle)
            for rows in chunk.rows
        ]
        for item in converted:
            seen.setdefault(item.rows.key, item.rows.source.topic)
            _count(summary, item)
            if sinks.piece is not None:
                sinks.piece(item)
        for output in outputs:
            output.write(chunk.raw, converted)
        if sinks.chunk is not None:
            sinks.chunk(converted)
        summary.messages_read += chunk.messages_read
        summary.fast_messages += chunk.fast
        summary.deserialized_messages += chunk.deserialized
        read.update(chunk.per_topic)
        if sinks.progress is not None:
            sinks.progress(summary.messages_read, total)
    summary.series = list(seen)
    summary.topics = list(dict.fromkeys(seen.values()))
    return read


def _count(summary: Summary, item: Converted) -> None:
    """Add one converted piece's samples, rejections, covariances and gimbal locks."""
    if item.std is not None:
        summary.covariances += int((~np.isnan(item.std).all(axis=1)).sum())
    summary.samples += int(len(item.bad) - item.bad.sum())
    summary.rejected += int(item.bad.sum())
    if item.gimbal_lock is not None:
        summary.gimbal_locks += int(item.gimbal_lock.sum())


def read_orientations(
    inputs: Union[PathArg, Sequence[PathArg]],
    topics: Optional[Sequence[str]] = None,
    to: str = 'euler',
    axes: str = core.DEFAULT_AXES,
    degrees: bool = False,
    *,
    unwrap: bool = False,
    normalize: bool = False,
    vector_input: Optional[str] = None,
    fields: FieldsArg = None,
    covariance: bool = False,
    covariance_interpretation: str = 'fixed_axes',
) -> dict[SeriesKey, Series]:
    """
    Convert a bag (or the parts of one recording) to {series key: Series}.

    Keys: the topic; for a [*] field path (TFMessage, ``fields``), (topic,
    child_frame) or '<topic>[<i>]' per element.  Same conventions as the
    command: ``to`` one of euler, axis_angle, rotation_vector, quaternion,
    matrix; Euler angles in the order of ``axes``; radians unless ``degrees``;
    ``covariance`` adds the Euler angles' std and covariance (see Series).
    Raises BagError for a bad bag, topic or field; warns (UnreadMessagesWarning)
    for a topic of which rosbags yields fewer messages than the bag counts.
    """
    paths = [inputs] if isinstance(inputs, (str, PathLike)) else list(inputs)
    options = Options(
        to=to,
        axes=axes,
        degrees=degrees,
        unwrap=unwrap,
        normalize=normalize,
        vector_input=vector_input,
        covariance=covariance,
        covariance_interpretation=covariance_interpretation,
    )
    parts: dict[SeriesKey, list[Converted]] = {}
    summary = convert_bag(
        paths,
        options,
        topics=topics,
        fields=fields,
        sink=lambda item: parts.setdefault(item.rows.key, []).append(item),
    )
    for item in summary.not_converted:
        if item.reason == UNREAD:
            warnings.warn(f'{item.topic}: {item.detail}', UnreadMessagesWarning, stacklevel=2)
    columns = value_columns(options)
    result: dict[SeriesKey, Series] = {}
    for key, items in parts.items():
        first = items[0].rows
        result[key] = Series(
            topic=first.source.topic,
            child_frame=first.child_frame,
            type_name=first.source.type_name,
            columns=columns,
            stamped=first.stamped,
            receive_ns=np.concatenate([i.rows.receive_ns for i in items]),
            stamp_ns=np.concatenate([i.rows.stamp_ns for i in items]),
            frame_ids=np.concatenate([i.rows.frame_ids for i in items]),
            values=np.concatenate([i.values for i in items]),
            bad=np.concatenate([i.bad for i in items]),
            gimbal_lock=np.concatenate([i.gimbal_lock for i in items])
            if options.to == 'euler'
            else None,
            field_path=first.source.path_text,
            element=first.element,
            std_columns=std_columns(options),
            std=np.concatenate([i.std for i in items]) if covariance else None,
            covariance=np.concatenate([i.covariance for i in items]) if covariance else None,
        )
    return result
