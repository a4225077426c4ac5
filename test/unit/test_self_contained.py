"""The clone is all a user has: no file of the repository reaches for a folder beside it (the
steering repo's shared/ is not there for a user)."""
import os
import re
import subprocess

from support import ROOT

OUTSIDE = re.compile(r"\.\./shared|P3DX_SHARED|os\.path\.dirname\(ROOT\)")


def test_no_file_reads_from_beside_the_repository():
    files = subprocess.run(["git", "ls-files", "-co", "--exclude-standard"], cwd=ROOT,
                           stdout=subprocess.PIPE, text=True, check=True).stdout.split("\n")
    this = os.path.relpath(__file__, ROOT)
    offenders = []
    for name in files:
        path = os.path.join(ROOT, name)
        if not name or name == this or not os.path.isfile(path):
            continue
        with open(path, "rb") as f:
            text = f.read().decode("utf-8", "replace")
        offenders += ["%s:%d" % (name, text[:m.start()].count("\n") + 1)
                      for m in OUTSIDE.finditer(text)]
    assert not offenders, offenders
