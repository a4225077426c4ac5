"""The localizer node's calibration file: written whole, read back, and refused with the file
and the field named when it is not one (the node then starts uncalibrated)."""
import pytest

from p3dx_sokoban.localization import OdometryCalibration
from p3dx_sokoban.localizer_node import read_calibration, write_calibration


def test_a_calibration_file_is_read_back_as_written(tmp_path):
    path = str(tmp_path / "cal" / "player-01.yaml")
    assert read_calibration(path, "player-01") is None          # not calibrated yet
    learnt = OdometryCalibration(0.9871234567, 0.0042, 0.991, 0.0061)
    write_calibration(path, "player-01", learnt)
    back = read_calibration(path, "player-01")
    assert back == OdometryCalibration(0.987123, 0.0042, 0.991, 0.0061)
    assert [p.name for p in (tmp_path / "cal").iterdir()] == ["player-01.yaml"]
    with pytest.raises(ValueError, match="player-01.yaml: the calibration of player-01, not "
                                         "of player-02"):
        read_calibration(path, "player-02")


def test_a_file_that_is_no_calibration_is_named_with_what_is_wrong(tmp_path):
    broken = tmp_path / "broken.yaml"
    broken.write_text("rotation_scale: [0.99\n")
    with pytest.raises(ValueError, match="broken.yaml: "):
        read_calibration(str(broken), "player-01")
    partial = tmp_path / "partial.yaml"
    partial.write_text("robot: player-01\nrotation_scale: 0.99\nrotation_scale_sd: 0.01\n")
    with pytest.raises(ValueError, match="partial.yaml: translation_scale is None, not a number"):
        read_calibration(str(partial), "player-01")
