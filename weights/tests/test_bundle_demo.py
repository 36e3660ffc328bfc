"""bundle_demo: the furthest phase's export is bundled, and the training log keeps the phases
the runs directory does not hold."""
import json
import os
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", ".."))
from weights.train import bundle_demo  # noqa: E402


def write_lines(path, entries):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        f.writelines(json.dumps(e) + "\n" for e in entries)


class BundleTest(unittest.TestCase):
    def test_new_phase_replaces_its_lines_and_keeps_the_others(self):
        with tempfile.TemporaryDirectory() as runs, tempfile.TemporaryDirectory() as out:
            write_lines(os.path.join(out, "cogstereo-demo.train.log"),
                        [{"phase": "dav2", "step": 10}, {"phase": "stage1", "step": 10}, {"phase": "frozen-bn", "step": 99}])
            for phase, content in (("stage2", b"older"), ("frozen-bn", b"newest")):
                os.makedirs(os.path.join(runs, phase))
                with open(os.path.join(runs, phase, "cogstereo-demo.safetensors"), "wb") as f:
                    f.write(content)
            write_lines(os.path.join(runs, "frozen-bn", "train.log"), [{"step": 10}, {"step": 20}])
            bundled = bundle_demo.bundle(runs, out)
            self.assertEqual(bundled, os.path.join(runs, "frozen-bn", "cogstereo-demo.safetensors"))
            with open(os.path.join(out, "cogstereo-demo.safetensors"), "rb") as f:
                self.assertEqual(f.read(), b"newest")
            with open(os.path.join(out, "cogstereo-demo.train.log")) as f:
                lines = [json.loads(line) for line in f]
            self.assertEqual(lines, [{"phase": "dav2", "step": 10}, {"phase": "stage1", "step": 10},
                                     {"phase": "frozen-bn", "step": 10}, {"phase": "frozen-bn", "step": 20}])

    def test_no_export_is_an_error_naming_the_directory(self):
        with tempfile.TemporaryDirectory() as runs, tempfile.TemporaryDirectory() as out:
            with self.assertRaises(FileNotFoundError) as caught:
                bundle_demo.bundle(runs, out)
            self.assertIn(runs, str(caught.exception))


if __name__ == "__main__":
    unittest.main()
