"""The Kubernetes examples (examples/kubernetes/) are valid YAML with the fields an Indexed Job
and its merge need: no cluster runs them here, so this is what is checked. The shard count in
the command must equal the Job's completions, the shard index must come from
JOB_COMPLETION_INDEX, and the merge must read the directory the shards write."""
import os
import re
import unittest

import yaml

EXAMPLES = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "examples", "kubernetes")


def load(name):
    with open(os.path.join(EXAMPLES, name)) as f:
        docs = list(yaml.safe_load_all(f))
    assert len(docs) == 1, f"{name}: one document expected, got {len(docs)}"
    return docs[0]


def command_line(container):
    return " ".join(container.get("command", []) + container.get("args", []))


def mounted(pod, container, path):
    """The claim name of the volume mounted at the top of `path`."""
    for m in container["volumeMounts"]:
        if path.startswith(m["mountPath"] + "/"):
            volume = next(v for v in pod["volumes"] if v["name"] == m["name"])
            return volume["persistentVolumeClaim"]["claimName"], m.get("readOnly", False)
    raise AssertionError(f"nothing is mounted at {path}")


class KubernetesManifests(unittest.TestCase):
    def test_shards_are_an_indexed_job_whose_index_and_count_reach_the_command(self):
        job = load("eval-shards.yaml")
        self.assertEqual((job["apiVersion"], job["kind"]), ("batch/v1", "Job"))
        spec = job["spec"]
        self.assertEqual(spec["completionMode"], "Indexed")
        pod = spec["template"]["spec"]
        self.assertEqual(pod["restartPolicy"], "Never")
        (container,) = pod["containers"]
        line = command_line(container)
        shard = re.search(r'--shard "\$JOB_COMPLETION_INDEX/(\d+)"', line)
        self.assertIsNotNone(shard, line)
        self.assertEqual(int(shard.group(1)), spec["completions"])
        self.assertLessEqual(spec["parallelism"], spec["completions"])
        self.assertEqual(container["command"][:2], ["/bin/sh", "-c"])  # the shell expands the index
        self.assertEqual(container["resources"]["limits"]["nvidia.com/gpu"], 1)
        results = re.search(r"--results (\S+)", line).group(1)
        self.assertEqual(mounted(pod, container, results)[1], False)
        for option in ("--root", "--weights"):
            self.assertEqual(mounted(pod, container, re.search(option + r" (\S+)", line).group(1))[1], True)
        cache = {e["name"]: e["value"] for e in container["env"]}["COGSTEREO_CACHE_DIR"]
        self.assertEqual(mounted(pod, container, cache), mounted(pod, container, results))

    def test_merge_reads_what_the_shards_write(self):
        shards, merge = load("eval-shards.yaml"), load("eval-merge.yaml")
        self.assertEqual((merge["apiVersion"], merge["kind"]), ("batch/v1", "Job"))
        pod = merge["spec"]["template"]["spec"]
        (container,) = pod["containers"]
        self.assertEqual(container["command"][:3], ["cogstereo", "eval", "--merge"])
        shard_pod = shards["spec"]["template"]["spec"]
        (shard_container,) = shard_pod["containers"]
        results = re.search(r"--results (\S+)", command_line(shard_container)).group(1)
        self.assertEqual(container["command"][3], results)
        self.assertEqual(mounted(pod, container, results)[0], mounted(shard_pod, shard_container, results)[0])
        self.assertNotIn("resources", container)  # no GPU for a merge


if __name__ == "__main__":
    unittest.main()
