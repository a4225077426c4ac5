"""PELEA's configuration reader: LPELEA's rules, and clear errors for missing or wrong keys."""
import pytest

from pelea.config import ConfigError, load
from pelea.core import NodeType
from support import DOMAINS

GOOD = """<configuration>
  <term name="IP" value="127.0.0.1"/>
  <term name="port" value="1099"/>
  <term name="DOMAIN" value="{d}/sokoban-twoplayer.pddl"/>
  <term name="PROBLEM" value="{d}/experiment-2.pddl"/>
  <term name="TEMP_DIR" value="tmp/"/>
  <anything id="M1"><term name="TYPE" value="7"/><term name="NETWORK" value="1,2,0,0,1,1,1,0"/></anything>
  <node id="PLAYER-01"><term name="TYPE" value="2"/><x name="IP" value="10.0.0.2"/><x name="PORT" value="9001"/></node>
</configuration>
"""


def write(tmp_path, text):
    path = tmp_path / "configuration.xml"
    path.write_text(text)
    return str(path)


def test_lpelea_rules(tmp_path):
    config = load(write(tmp_path, GOOD.format(d=DOMAINS)))
    assert config.get("general", "Port") == "1099"            # keys are case-insensitive
    assert config.get("PLAYER-01", "IP") == "10.0.0.2"        # element names do not matter
    assert config.node_type("M1") == NodeType.MONITORING
    assert config.nodes_of_type(NodeType.EXECUTION) == ["PLAYER-01"]
    assert config.network("M1") == {NodeType.DECISION_SUPPORT: 1, NodeType.EXECUTION: 2,
                                     NodeType.LOW_LEVEL_PLANNER: 1, NodeType.LOW_TO_HIGH: 1,
                                     NodeType.MONITORING: 1}
    assert config.path_value("GENERAL", "TEMP_DIR") == str(tmp_path / "tmp")


@pytest.mark.parametrize("change,words", [
    (lambda t: t.replace('<term name="IP" value="127.0.0.1"/>', ""), "missing GENERAL.IP"),
    (lambda t: t.replace('value="1099"', 'value="ten"'), "PORT must be a whole number"),
    (lambda t: t.replace("experiment-2.pddl", "nowhere.pddl"), "does not exist"),
    (lambda t: t.replace('<term name="TYPE" value="2"/>', '<term name="TYPE" value="12"/>'),
     "PLAYER-01.TYPE = '12' is not a node type"),
    (lambda t: t.replace("<anything", "<anything/><broken"), "malformed XML"),
    (lambda t: t.replace('<x name="PORT" value="9001"/>', '<x name="PORT"/>'),
     "needs name and value"),
    (lambda t: t.replace(' id="M1"', ""), "a block needs an id"),
    (lambda t: '<!DOCTYPE c [<!ENTITY x "y">]>' + t, "DOCTYPE"),
    (lambda t: t.replace("<anything", '<term name="TEMPORAL" value="YES"/><anything'),
     "temporal PDDL is not supported"),
])
def test_bad_configurations_are_named(tmp_path, change, words):
    with pytest.raises(ConfigError) as info:
        load(write(tmp_path, change(GOOD.format(d=DOMAINS))))
    assert words in str(info.value) and "configuration.xml" in str(info.value)


def test_network_errors_name_the_line(tmp_path):
    config = load(write(tmp_path, GOOD.format(d=DOMAINS).replace("1,2,0,0,1,1,1,0", "1,2,0")))
    with pytest.raises(ConfigError, match=r"configuration.xml:7: M1.NETWORK needs 8"):
        config.network("M1")


@pytest.mark.parametrize("term,words", [
    ('<x name="HOME" value="pos-1-1"/>', "PLAYER-01.HOME = 'pos-1-1' is not a floor cell"),
    ('<x name="HOME" value="kitchen"/>', "PLAYER-01.HOME = 'kitchen' is not a floor cell"),
])
def test_monitoring_names_a_bad_home_cell(tmp_path, term, words):
    from pelea.nodes import Monitoring
    text = GOOD.format(d=DOMAINS).replace('<x name="PORT" value="9001"/>',
                                          '<x name="PORT" value="9001"/>' + term)
    with pytest.raises(ConfigError) as info:
        Monitoring(load(write(tmp_path, text)), "M1")
    assert words in str(info.value) and "configuration.xml:8" in str(info.value)


def test_monitoring_names_a_bad_execution_mode(tmp_path):
    from pelea.nodes import Monitoring
    text = GOOD.format(d=DOMAINS).replace(
        '<term name="NETWORK"', '<term name="EXECUTION_MODE" value="paralel"/><term name="NETWORK"')
    with pytest.raises(ConfigError, match=r"configuration.xml:7: M1.EXECUTION_MODE = 'paralel' "
                                          r"is neither sequential nor parallel"):
        Monitoring(load(write(tmp_path, text)), "M1")


def test_monitoring_takes_a_home_cell(tmp_path):
    from pelea.nodes import Monitoring
    from pelea.transport import free_port
    text = GOOD.format(d=DOMAINS).replace('<x name="PORT" value="9001"/>',
                                          '<x name="PORT" value="9001"/><x name="HOME" '
                                          'value="pos-3-2"/>').replace("1099", str(free_port()))
    m = Monitoring(load(write(tmp_path, text)), "M1")
    try:
        assert m.homes == {"player-01": (3, 2), "player-02": (8, 2)}   # player-02: its start
        assert m.battery_min == 11.0
    finally:
        m.hub.close()
