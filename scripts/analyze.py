#!/usr/bin/python3
"""Post-process one msnav results file (docs/results-format.md).

    scripts/analyze.py RESULTS.h5 [--out DIR] [--variant NAME] [--root-seed SEED]

The work is done by the msnav package (python/msnav, `msnav.analysis`); this
command finds it beside this script (the repository's python/, or the image's
/opt/msnav/python) and runs it. See `python3 -m msnav.analysis` for the same.
"""

import sys
from pathlib import Path

_PACKAGE_ROOT = Path(__file__).resolve().parent.parent / "python"
if (_PACKAGE_ROOT / "msnav").is_dir():
    sys.path.insert(0, str(_PACKAGE_ROOT))

from msnav.analysis import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main())
