"""tools/setup.sh's apt step on a machine whose package sources cannot be reached: it stops at
once with a message that says so (apt's own update only warns, leaving old lists behind)."""
import os
import subprocess

from support import ROOT


def test_unreachable_package_sources_stop_set_up_with_a_clear_message(tmp_path):
    # an apt of its own: lists and cache in tmp_path, one source on a closed loopback port
    for d in ("lists/partial", "cache/archives/partial", "parts"):
        (tmp_path / d).mkdir(parents=True)
    (tmp_path / "sources.list").write_text("deb http://127.0.0.1:9/debian bookworm main\n")
    (tmp_path / "apt.conf").write_text(
        'Dir::Etc::sourcelist "%s/sources.list";\nDir::Etc::sourceparts "%s/parts";\n'
        'Dir::State::Lists "%s/lists";\nDir::Cache "%s/cache";\n'
        % (tmp_path, tmp_path, tmp_path, tmp_path))
    script = ("source %s/tools/setup.sh; APT_PACKAGES=(p3dx-no-such-package); install_apt; "
              "echo 'went on'" % ROOT)
    run = subprocess.run(["bash", "-c", script], env=dict(os.environ,
                                                          APT_CONFIG=str(tmp_path / "apt.conf")),
                         stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=120)
    assert run.returncode == 1, run.stdout
    assert "went on" not in run.stdout
    assert "apt-get update could not read every package source" in run.stdout
    assert "check the network or /etc/apt/sources.list" in run.stdout
