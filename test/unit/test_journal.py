"""Monitoring's journal (pelea.journal): every record durable, readable after a crash at any
byte."""
import pytest

from pelea.journal import Journal, JournalError, positions, read, unfinished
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


def test_a_torn_journal_opened_again_cuts_the_torn_line_and_goes_on(tmp_path):
    path = tmp_path / "journal.jsonl"
    written = write_some(path)
    data = path.read_bytes()
    ends = [0] + [i + 1 for i, b in enumerate(data) if b == ord("\n")]
    for length in range(len(data) + 1):
        path.write_bytes(data[:length])
        again = Journal(str(path))
        again.write("resume")
        again.close()
        records, torn = read(str(path))
        whole = sum(1 for end in ends[1:] if end <= length)
        assert not torn and records[:-1] == written[:whole], length
        assert records[-1]["event"] == "resume" and records[-1]["seq"] == whole + 1


def mission(path, *events):
    journal = Journal(str(path))
    for event, fields in events:
        journal.write(event, **fields)
    journal.close()
    return read(str(path))[0]


def test_a_mission_without_a_result_is_resumed_from_what_it_verified(tmp_path):
    records = mission(
        tmp_path / "j.jsonl",
        ("start", {"problem": "p"}),
        ("plan", {"kind": "planning", "steps": ["(move a b)"], "seconds": 0.5}),
        ("done", {"actions": ["(move a b)", "(push-to-goal a s b c d)"],
                  "positions": {"player-01": ["pos-2-2"]}, "headings": {"player-01": "dir-up"}}),
        ("failed", {"reasons": [], "positions": {"player-01": ["pos-3-2"]},
                    "low_level_moves": 5, "bound": 12.5}),
        ("replan", {"number": 1, "why": "x"}),
        ("plan", {"kind": "replanning", "steps": [], "seconds": 0.25}),
        ("dispatch", {"actions": ["(move b c)"]}))
    r = unfinished(records)
    assert r.started == records[0]["time"] and r.resumes == 0
    assert r.actions == ["(move a b)", "(push-to-goal a s b c d)"] and r.pushes == 1
    assert r.positions == {"player-01": ["pos-3-2"]} and r.headings == {"player-01": "dir-up"}
    assert (r.low_level_moves, r.bound) == (5, 12.5)
    assert r.replans == 1 and r.episodes == [{"type": "PLANNING", "time": 0.5},
                                             {"type": "REPLANNING", "time": 0.25}]


def test_only_the_last_mission_counts_and_an_ended_one_is_not_resumed(tmp_path):
    path = tmp_path / "j.jsonl"
    assert unfinished(mission(path, ("start", {}), ("result", {"outcome": "SOLVED"}))) is None
    records = mission(path, ("start", {}), ("done", {"actions": ["(a)"], "positions": {}}),
                      ("resume", {}))
    r = unfinished(records)
    assert r.started == records[2]["time"] and r.actions == ["(a)"] and r.resumes == 1
    assert r.positions is None                # the empty positions say nothing
    assert unfinished([]) is None
