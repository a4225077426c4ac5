"""Monitoring's journal (pelea.journal): every record durable, readable after a crash at any
byte."""
import pytest

from pelea.journal import Journal, JournalError, positions, read
from pelea.pddl import Atom


def write_some(path):
    journal = Journal(str(path))
    written = [journal.write("plan", steps=["(move a b c)"], why=None),
               journal.write("dispatch", indices=[0], names="action 1"),
               journal.write("done", index=0, positions={"player-01": ["pos-2-2"]}),
               journal.write("replan", number=1, why="action 2 did not go as expected"),
               journal.write("result", outcome="SOLVED", message="")]
    journal.close()
    return written


def test_a_crash_at_any_byte_leaves_every_whole_record_readable(tmp_path):
    path = tmp_path / "journal.jsonl"
    written = write_some(path)
    data = path.read_bytes()
    ends = [i + 1 for i, b in enumerate(data) if b == ord("\n")]
    cut = tmp_path / "cut.jsonl"
    for length in range(len(data) + 1):
        cut.write_bytes(data[:length])
        records, torn = read(str(cut))
        whole = sum(1 for end in ends if end <= length)
        assert records == written[:whole], length
        assert torn == (length not in ends and length > 0), length


def test_a_journal_opened_again_goes_on_numbering(tmp_path):
    path = tmp_path / "journal.jsonl"
    write_some(path)
    again = Journal(str(path))
    assert again.write("start")["seq"] == 6
    again.close()
    assert [r["seq"] for r in read(str(path))[0]] == [1, 2, 3, 4, 5, 6]


def test_a_bad_record_before_the_last_is_an_error_naming_its_line(tmp_path):
    path = tmp_path / "journal.jsonl"
    write_some(path)
    lines = path.read_text().splitlines(keepends=True)
    lines[1] = "not json\n"
    path.write_text("".join(lines))
    with pytest.raises(JournalError, match=r"journal.jsonl:2: "):
        read(str(path))


def test_positions_name_every_robots_and_boxes_cells():
    state = {Atom("at", ("player-01", "pos-2-2")), Atom("big-at", ("big-01", "pos-4-5")),
             Atom("big-at", ("big-01", "pos-4-4")), Atom("clear", ("pos-3-3",))}
    assert positions(state) == {"player-01": ["pos-2-2"], "big-01": ["pos-4-4", "pos-4-5"]}
