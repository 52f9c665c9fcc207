"""A results file with a damaged chunk (bytes flipped inside a Fletcher32-checksummed
chunk, as msnav writes them): msnav.load(verify=True) names the dataset, and
scripts/analyze.py exits 2 with one line naming it, never a traceback or a crash.

Run from the repository root:
    /usr/bin/python3 -m unittest discover -s tests/python -v
"""

import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

import h5py
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import msnav_synthetic as syn  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "python"))
import msnav  # noqa: E402
from msnav.results import ResultsError  # noqa: E402

SCRIPT = REPO / "scripts" / "analyze.py"
PYTHON = "/usr/bin/python3"
STEPS = {"env1_open": {"small": [40, 50, 60], "multiscale": [30, 35, 45]}}


def checksummed_copy(f, where):
    """Rewrites dataset `where` chunked with shuffle, deflate and Fletcher32 (msnav's filters)."""
    data = f[where][()]
    del f[where]
    f.create_dataset(where, data=data, chunks=data.shape, shuffle=True, compression="gzip",
                     compression_opts=4, fletcher32=True)


def flip_chunk_bytes(path, where):
    """Flips 8 bytes in the middle of the first stored chunk of `where`."""
    with h5py.File(path, "r") as f:
        info = f[where].id.get_chunk_info(0)
    with open(path, "r+b") as raw:
        raw.seek(info.byte_offset + info.size // 2)
        block = raw.read(8)
        raw.seek(info.byte_offset + info.size // 2)
        raw.write(bytes(b ^ 0x5A for b in block))


class DamagedChunks(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory(prefix="msnav-damaged-")
        cls.dir = Path(cls.tmp.name)
        cls.good = cls.dir / "good.h5"
        syn.write_path_efficiency(cls.good, STEPS, version=2)
        with msnav.load(cls.good) as res:
            cls.where = "/" + res.trial_group_path(0).strip("/") + "/trajectory"
        with h5py.File(cls.good, "r+") as f:
            checksummed_copy(f, cls.where)
        cls.damaged = cls.dir / "damaged.h5"
        cls.damaged.write_bytes(cls.good.read_bytes())
        flip_chunk_bytes(cls.damaged, cls.where)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_the_intact_file_verifies(self):
        with msnav.load(self.good, verify=True) as res:
            self.assertEqual(len(res.trials), 6)
            self.assertTrue(res.h5[self.where].fletcher32)

    def test_load_names_the_damaged_dataset(self):
        with self.assertRaises(ResultsError) as caught:
            msnav.load(self.damaged, verify=True)
        self.assertIn(self.where, str(caught.exception))
        self.assertIn("cannot be read", str(caught.exception))

    def test_analyze_exits_two_with_one_line(self):
        proc = subprocess.run([PYTHON, str(SCRIPT), str(self.damaged), "--out", str(self.dir / "report")],
                              capture_output=True, text=True, timeout=300)
        self.assertEqual(proc.returncode, 2, proc.stderr)
        self.assertNotIn("Traceback", proc.stderr)
        self.assertEqual(proc.stdout, "")
        lines = proc.stderr.strip().splitlines()
        self.assertEqual(len(lines), 1, proc.stderr)
        self.assertIn(str(self.damaged), lines[0])
        self.assertIn(self.where, lines[0])
        self.assertFalse((self.dir / "report" / "report.md").exists())

    def test_a_foreign_hdf5_file_is_one_line_too(self):
        foreign = self.dir / "foreign.h5"
        with h5py.File(foreign, "w") as f:
            f.create_dataset("x", data=np.arange(10), chunks=(5,), fletcher32=True)
        proc = subprocess.run([PYTHON, str(SCRIPT), str(foreign), "--out", str(self.dir / "foreign_report")],
                              capture_output=True, text=True, timeout=300)
        self.assertEqual(proc.returncode, 2, proc.stderr)
        self.assertNotIn("Traceback", proc.stderr)
        self.assertEqual(len(proc.stderr.strip().splitlines()), 1, proc.stderr)


if __name__ == "__main__":
    unittest.main()
