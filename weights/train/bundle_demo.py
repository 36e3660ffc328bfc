"""Copies the demo model demo_recipe.sh has reached into weights/bundled/: the furthest stage's
export as cogstereo-demo.safetensors, and every phase's train.log, tagged, as
cogstereo-demo.train.log. Then remake the golden that ties the tests to it:
weights/make_goldens.py --only cogstereo-demo-bundled_96x128.

  /usr/bin/python3 -m weights.train.bundle_demo RUNS
"""
import json
import os
import shutil
import sys

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
BUNDLED = os.path.join(ROOT, "weights", "bundled")
PHASES = ("dav2", "stage1", "stage2", "frozen-bn")


def bundle(runs, out_dir=BUNDLED):
    exports = [os.path.join(runs, p, "cogstereo-demo.safetensors") for p in ("frozen-bn", "stage2", "stage1")]
    found = [p for p in exports if os.path.exists(p)]
    if not found:
        raise FileNotFoundError(f"no export under {runs} (stage1/, stage2/ or frozen-bn/cogstereo-demo.safetensors)")
    shutil.copyfile(found[0], os.path.join(out_dir, "cogstereo-demo.safetensors"))
    with open(os.path.join(out_dir, "cogstereo-demo.train.log"), "w") as log:
        for phase in PHASES:
            path = os.path.join(runs, phase, "train.log")
            if os.path.exists(path):
                for line in open(path):
                    log.write(json.dumps({"phase": phase, **json.loads(line)}) + "\n")
    return found[0]


def main(argv):
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    print(f"bundled {bundle(argv[1])}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
