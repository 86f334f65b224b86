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
The bag tool never writes over or into its input, and its outputs appear together or not at all.

Every misuse runs the command as a user does (a subprocess) on real bag
files written with rosbags (ROS 2 sqlite3 and mcap folders, a ROS 1 .bag),
copied fresh into each test's folder, and checks: exit status 2, one line
naming both paths, every input file's sha256 unchanged, and nothing left
behind (no output, no temporary).
"""

import os
import shutil
import signal

from bag_helpers import (
    header,
    listing,
    one_line_error,
    pose,
    read_csv,
    run_bag,
    run_bag_limited,
    T,
    tree_hashes,
    write_bag,
)
import numpy as np
import pytest
from rosbags.rosbag1 import Writer as Writer1
from rosbags.typesys import get_typestore, Stores
from rotation_converter.files.atomic import AtomicFile, publish_all
from rotation_converter.files.errors import BagError

BASE_NS = 1_700_000_000 * 10**9
MESSAGES = 60


def _messages():
    """Return PoseStamped messages turning about z, and a String topic: a CSV, a plot, a bag."""
    out = []
    for i in range(MESSAGES):
        yaw = 0.05 * i
        q = (0.0, 0.0, np.sin(yaw / 2), np.cos(yaw / 2))
        out.append(
            (
                '/pose',
                'geometry_msgs/msg/PoseStamped',
                BASE_NS + i * 10**7,
                T['geometry_msgs/msg/PoseStamped'](
                    header=header(1_700_000_000, i, 'map'), pose=pose(q)
                ),
            )
        )
        out.append(
            (
                '/chatter',
                'std_msgs/msg/String',
                BASE_NS + i * 10**7 + 1,
                T['std_msgs/msg/String'](data='x'),
            )
        )
    return out


def _ros1_bag(path):
    store = get_typestore(Stores.ROS1_NOETIC)
    types = store.types
    with Writer1(path) as writer:
        conn = writer.add_connection('/pose', 'geometry_msgs/msg/PoseStamped', typestore=store)
        for i in range(MESSAGES):
            msg = types['geometry_msgs/msg/PoseStamped'](
                header=types['std_msgs/msg/Header'](
                    seq=i,
                    stamp=types['builtin_interfaces/msg/Time'](sec=1_700_000_000, nanosec=i),
                    frame_id='map',
                ),
                pose=types['geometry_msgs/msg/Pose'](
                    position=types['geometry_msgs/msg/Point'](x=0, y=0, z=0),
                    orientation=types['geometry_msgs/msg/Quaternion'](x=0, y=0, z=0, w=1),
                ),
            )
            writer.write(
                conn,
                BASE_NS + i * 10**7,
                bytes(store.serialize_ros1(msg, 'geometry_msgs/msg/PoseStamped')),
            )
    return path


@pytest.fixture(scope='module')
def originals(tmp_path_factory):
    """One bag of each kind, written once; tests work on copies."""
    root = tmp_path_factory.mktemp('originals')
    return {
        'sqlite3': write_bag(root / 'drive', 'sqlite3', _messages()),
        'mcap': write_bag(root / 'drive_mcap', 'mcap', _messages()),
        'ros1': _ros1_bag(root / 'drive.bag'),
    }


@pytest.fixture
def work(originals, tmp_path):
    """Copy every bag into tmp_path/work: {kind: path}."""
    folder = tmp_path / 'work'
    folder.mkdir()
    copies = {}
    for kind, path in originals.items():
        target = folder / path.name
        if path.is_dir():
            shutil.copytree(path, target)
        else:
            shutil.copy2(path, target)
        copies[kind] = target
    return copies


def storage_file(bag):
    return next(p for p in bag.iterdir() if p.suffix in ('.db3', '.mcap'))


def refused(work, args, *needles):
    """Run, expect a one-line refusal naming ``needles``, input bytes unchanged, nothing new."""
    folder = next(iter(work.values())).parent.parent
    before_hashes, before_names = tree_hashes(*work.values()), listing(folder)
    line = one_line_error(run_bag(*args), *map(str, needles))
    assert tree_hashes(*work.values()) == before_hashes
    assert listing(folder) == before_names, 'the run left something behind'
    return line


# ---- an output that is, or lies in, an input -----------------------------------------------


@pytest.mark.parametrize('option', ['--csv', '--plot'])
def test_output_equal_to_the_storage_file_of_an_input_folder(work, option):
    bag = work['sqlite3']
    target = storage_file(bag)
    line = refused(work, [bag, option, target], option, target, bag)
    assert 'input bag folder' in line


@pytest.mark.parametrize('option', ['--csv', '--plot'])
def test_output_equal_to_metadata_yaml(work, option):
    bag = work['mcap']
    refused(work, [bag, option, bag / 'metadata.yaml'], bag / 'metadata.yaml', bag)


def test_output_equal_to_an_input_mcap_file(work):
    target = storage_file(work['mcap'])
    line = refused(work, [target, '--csv', target], target)
    assert 'is the input' in line


def test_output_equal_to_an_input_db3_file_and_its_metadata(work):
    target = storage_file(work['sqlite3'])
    refused(work, [target, '--plot', target], target)
    # The folder of a storage file given alone is still a bag folder: its metadata.yaml is kept.
    metadata = work['sqlite3'] / 'metadata.yaml'
    refused(work, [target, '--csv', metadata], metadata, work['sqlite3'])


@pytest.mark.parametrize('option', ['--csv', '--plot', '--out-bag'])
def test_output_equal_to_a_ros1_bag(work, option):
    bag = work['ros1']
    line = refused(work, [bag, option, bag], option, bag)
    assert 'is the input' in line


def test_out_bag_equal_to_the_input_folder_and_new_files_inside_it(work):
    bag = work['sqlite3']
    refused(work, [bag, '--out-bag', bag], '--out-bag', bag)
    refused(work, [bag, '--out-bag', bag / 'converted'], bag / 'converted', bag)
    refused(work, [bag, '--csv', bag / 'rpy.csv'], bag / 'rpy.csv', 'input bag folder')


def test_dot_dot_symlinks_and_hard_links_are_resolved(work, tmp_path):
    bag = work['sqlite3']
    target = storage_file(bag)
    other = tmp_path / 'other'
    other.mkdir()
    dotted = other / '..' / 'work' / bag.name / target.name
    refused(work, [bag, '--csv', dotted], dotted, bag)
    link = tmp_path / 'link.csv'
    link.symlink_to(target)
    refused(work, [bag, '--csv', link], link, bag)
    link_dir = tmp_path / 'drive_link'
    link_dir.symlink_to(bag, target_is_directory=True)
    refused(work, [bag, '--plot', link_dir / target.name], link_dir / target.name, bag)
    refused(work, [link_dir, '--csv', target], target, bag)  # the input through a link
    hard = tmp_path / 'hard.csv'
    os.link(target, hard)
    refused(work, [target, '--csv', hard], hard, target)
    ros1_link = tmp_path / 'drive_link.bag'
    ros1_link.symlink_to(work['ros1'])
    refused(work, [work['ros1'], '--plot', ros1_link], ros1_link, work['ros1'])


def test_sqlite_journal_beside_an_input_file(work, tmp_path):
    alone = tmp_path / 'alone'
    alone.mkdir()
    db3 = alone / 'drive.db3'
    shutil.copy2(storage_file(work['sqlite3']), db3)
    journal = alone / 'drive.db3-journal'
    journal.write_bytes(b'')  # empty: not a hot journal, but part of the database
    before = tree_hashes(alone)
    one_line_error(run_bag(db3, '--csv', journal), str(journal), 'part of the input')
    assert tree_hashes(alone) == before and listing(alone) == ['drive.db3', 'drive.db3-journal']
    # Beside a lone storage file (no metadata.yaml), a new output is fine.
    assert run_bag(db3, '--csv', alone / 'rpy.csv').returncode == 0


def _case_insensitive(folder):
    probe = folder / 'case_probe'
    probe.write_text('')
    try:
        return (folder / 'CASE_PROBE').exists()
    finally:
        probe.unlink()


def test_case_of_names(work, tmp_path):
    """On a case-insensitive file system, DRIVE/x is inside drive/; elsewhere it is not."""
    bag = work['sqlite3']
    upper = bag.with_name(bag.name.upper())
    if _case_insensitive(tmp_path):
        refused(work, [bag, '--csv', upper / 'x.csv'], upper / 'x.csv', 'input bag folder')
        refused(
            work, [bag, '--csv', tmp_path / 'Out.csv', '--plot', tmp_path / 'out.CSV'], 'same file'
        )
    else:
        one_line_error(run_bag(bag, '--csv', upper / 'x.csv'), 'cannot write')
        result = run_bag(bag, '--csv', tmp_path / 'Out.csv', '--plot', tmp_path / 'out.CSV')
        assert result.returncode == 0, result.stderr
        assert (tmp_path / 'Out.csv').read_bytes()[:5] == b'topic'
        assert (tmp_path / 'out.CSV').read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'


def test_an_output_beside_the_input_is_written(work, tmp_path):
    bag = work['sqlite3']
    before = tree_hashes(bag)
    result = run_bag(bag, '--csv', tmp_path / 'rpy.csv', '--out-bag', tmp_path / 'copy')
    assert result.returncode == 0, result.stderr
    assert tree_hashes(bag) == before
    assert len(read_csv(tmp_path / 'rpy.csv')) == MESSAGES


# ---- outputs that collide, inputs given twice ----------------------------------------------


def test_two_outputs_that_are_one_file(work, tmp_path):
    bag = work['sqlite3']
    x = tmp_path / 'x'
    refused(work, [bag, '--csv', x, '--plot', x], '--csv', '--plot', x, 'same file')
    refused(work, [bag, '--csv', x, '--plot', tmp_path / 'work' / '..' / 'x'], 'same file')
    x.write_text('old\n')
    link = tmp_path / 'x_link'
    link.symlink_to(x)
    refused(work, [bag, '--csv', x, '--plot', link], 'same file')
    assert x.read_text() == 'old\n'
    out = tmp_path / 'out'
    refused(work, [bag, '--out-bag', out, '--csv', out / 'x.csv'], out / 'x.csv', '--out-bag')


def test_an_input_given_twice_is_refused(work, tmp_path):
    bag = work['sqlite3']
    csv = tmp_path / 'x.csv'
    refused(work, [bag, bag, '--csv', csv], 'INPUT', bag, 'again')
    refused(work, [bag, tmp_path / 'work' / '..' / 'work' / bag.name, '--csv', csv], 'again')
    refused(work, [bag, storage_file(bag), '--csv', csv], storage_file(bag), 'part of')
    link = tmp_path / 'drive_link'
    link.symlink_to(bag, target_is_directory=True)
    refused(work, [link, bag, '--csv', csv], 'again')
    refused(work, [work['ros1'], work['ros1'], '--csv', csv], work['ros1'], 'again')


# ---- outputs appear together, or not at all ------------------------------------------------


def test_a_failing_output_leaves_none_behind(work, tmp_path):
    """The CSV is complete when the PNG fails (file size limit): neither appears, old CSV stays."""
    bag = work['sqlite3']
    csv, png = tmp_path / 'x.csv', tmp_path / 'x.png'
    csv.write_text('old\n')
    full = run_bag(bag, '--csv', tmp_path / 'size.csv', '--plot', tmp_path / 'size.png')
    assert full.returncode == 0, full.stderr
    csv_size, png_size = (
        (tmp_path / 'size.csv').stat().st_size,
        (tmp_path / 'size.png').stat().st_size,
    )
    assert csv_size * 2 < png_size  # a limit between the two lets the CSV through
    (tmp_path / 'size.csv').unlink()
    (tmp_path / 'size.png').unlink()
    before = listing(tmp_path)
    hashes = tree_hashes(*work.values())
    result = run_bag_limited(
        bag, '--csv', csv, '--plot', png, file_size_limit=(csv_size + png_size) // 2
    )
    line = one_line_error(result, str(png), 'cannot write')
    assert 'large' in line.lower()
    assert listing(tmp_path) == before and csv.read_text() == 'old\n'
    assert tree_hashes(*work.values()) == hashes


def test_a_failing_out_bag_leaves_none_behind(work, tmp_path):
    """The bag fills up first (file size limit) while the CSV is still small: nothing appears."""
    bag = work['sqlite3']
    before = listing(tmp_path)
    result = run_bag_limited(
        bag,
        '--csv',
        tmp_path / 'x.csv',
        '--out-bag',
        tmp_path / 'out',
        '--plot',
        tmp_path / 'x.png',
        file_size_limit=16 * 1024,
    )
    one_line_error(result, 'cannot write')
    assert listing(tmp_path) == before


def _two_finished_files(folder):
    """Return two finished outputs, a.csv (over an old one) and b.png, not yet published."""
    first, second = folder / 'a.csv', folder / 'b.png'
    first.write_text('old a\n')
    outputs = [AtomicFile(first), AtomicFile(second)]
    for output, text in zip(outputs, (b'new a\n', b'new b\n')):
        output.create().write(text)
        output.finish()
    return first, second, outputs


def test_publish_all_undoes_what_it_moved(tmp_path):
    """In process, with real files: the second output's place became a folder meanwhile."""
    first, second, outputs = _two_finished_files(tmp_path)
    second.mkdir()
    with pytest.raises(BagError, match='is a directory'):
        publish_all(outputs)
    for output in outputs:
        output.discard()
    assert first.read_text() == 'old a\n' and second.is_dir()
    assert listing(tmp_path) == ['a.csv', 'b.png']


def test_publish_all_moves_every_output(tmp_path):
    first, second, outputs = _two_finished_files(tmp_path)
    assert first.read_text() == 'old a\n' and not second.exists()
    publish_all(outputs)
    assert first.read_bytes() == b'new a\n' and second.read_bytes() == b'new b\n'
    assert listing(tmp_path) == ['a.csv', 'b.png']
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # handlers restored


@pytest.mark.parametrize('output', ['--csv', '--parquet'])
def test_a_table_that_fills_up_while_the_next_chunks_are_read_leaves_none_behind(
    tmp_path, output
):
    """The rows of each chunk are written while the next is read: a failed write still stops it."""
    from fleet_helpers import write_large_imu_bag

    bag = write_large_imu_bag(tmp_path / 'long', 200_000)  # four chunks
    out = tmp_path / 'out'
    out.mkdir()
    target = out / ('x.csv' if output == '--csv' else 'x.parquet')
    result = run_bag_limited(bag, output, target, file_size_limit=256 * 1024)
    one_line_error(result, str(target), 'cannot write')
    assert listing(out) == []
