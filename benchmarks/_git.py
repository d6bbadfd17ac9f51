"""The commit benchmark records carry: _common.commit(), marked "-dirty" when the work
tree has uncommitted changes to tracked files (results then belong to no commit)."""

from __future__ import annotations

import subprocess

from _common import HERE, commit


def revision() -> str:
    rev = commit()
    try:
        if subprocess.check_output(["git", "status", "--porcelain", "--untracked-files=no"],
                                   cwd=HERE, text=True, stderr=subprocess.DEVNULL).strip():
            rev += "-dirty"
    except Exception:
        pass
    return rev
