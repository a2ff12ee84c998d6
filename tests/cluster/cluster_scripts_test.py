#!/usr/bin/env python3
"""The cluster examples of scripts/cluster/ (docs/CLUSTER.md), run locally without a cluster.

On a synthetic world (one scene: a validation and two test scans of 5 frames), against one
plain `rio10 stats` run:
- Slurm: stats_shards.sbatch run once per array task with SLURM_ARRAY_TASK_ID (and the other
  variables Slurm sets) computes shard K/N; stats_merge.sbatch merges them to the same bytes;
  a missing shard makes the merge fail; a rerun of one task keeps its shard, an array from 1
  maps to 0..N-1 with RIO10_FIRST_TASK=1;
  submit_stats.sh queues the array and the dependent merge (a fake sbatch records the calls).
- Kubernetes: the Indexed Job's command, taken from the manifest and run by /bin/sh with the
  manifest's env and JOB_COMPLETION_INDEX = 0..completions-1, passes --shard K/N; the merge
  Job's command merges the shard files to the same bytes; N agrees between the manifests.
Environment: RIO10_EXE (build/rio10), RIO10_SOURCE_DIR (the repository).
"""
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile
import unittest

try:
    import yaml
except ImportError:  # pragma: no cover
    sys.exit("cluster_scripts_test: needs PyYAML (Debian: python3-yaml, scripts/setup.sh)")

SOURCE = pathlib.Path(os.environ.get("RIO10_SOURCE_DIR", pathlib.Path(__file__).parents[2]))
RIO10 = pathlib.Path(os.environ.get("RIO10_EXE", SOURCE / "build" / "rio10")).resolve()
SLURM = SOURCE / "scripts" / "cluster" / "slurm"
KUBERNETES = SOURCE / "scripts" / "cluster" / "kubernetes"

# A `rio10` for PATH that records its arguments (one line, NUL-separated) and then runs the
# real one, unless RIO10_FAKE_ONLY is set.
RECORDING_RIO10 = """#!/bin/sh
printf '%s\\0' "$@" >> "$RIO10_ARGS_LOG"
printf '\\n' >> "$RIO10_ARGS_LOG"
[ -n "$RIO10_FAKE_ONLY" ] && exit 0
exec "{real}" "$@"
"""


def run(args, env=None, check=True):
    result = subprocess.run(args, env=env, capture_output=True, text=True)
    if check and result.returncode != 0:
        raise AssertionError(f"{args} exited {result.returncode}:\n{result.stdout}{result.stderr}")
    return result


def recorded_calls(log):
    """The argument lists the recording rio10 (or sbatch) received, in call order."""
    if not log.exists():
        return []
    return [line.split("\0")[:-1] for line in log.read_text().splitlines() if line]


def shard_argument(call):
    return call[call.index("--shard") + 1]


class ClusterScripts(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = pathlib.Path(tempfile.mkdtemp(prefix="rio10-cluster-"))
        cls.world = cls.tmp / "world"
        cls.truth = cls.tmp / "world.hidden" / "test_gt.txt"
        run([str(RIO10), "synth", "--out", str(cls.world), "--scenes", "1", "--rescans", "3",
             "--frames", "5", "--width", "64", "--height", "114", "--quiet"])
        cls.whole = cls.tmp / "whole" / "stats.txt"
        run([str(RIO10), "stats", "--data", str(cls.world), "--split", "val", "test",
             "--ground-truth", str(cls.truth), "--out", str(cls.whole), "--quiet"])
        cls.bin = cls.tmp / "bin"
        cls.bin.mkdir()
        (cls.bin / "rio10").write_text(RECORDING_RIO10.replace("{real}", str(RIO10)))
        (cls.bin / "rio10").chmod(0o755)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def environment(self, log, **variables):
        env = {k: v for k, v in os.environ.items()
               if not k.startswith(("SLURM_", "RIO10_", "JOB_COMPLETION_INDEX"))}
        env["PATH"] = f"{self.bin}:{env.get('PATH', '/usr/bin:/bin')}"
        env["RIO10_ARGS_LOG"] = str(log)
        env.update({k: str(v) for k, v in variables.items()})
        return env

    # --- Slurm ---------------------------------------------------------------------------

    def slurm_task(self, out_dir, log, task_id, count, first=0, **extra):
        env = self.environment(
            log, SLURM_ARRAY_TASK_ID=task_id, SLURM_ARRAY_TASK_MIN=first,
            SLURM_ARRAY_TASK_MAX=first + count - 1, SLURM_ARRAY_TASK_COUNT=count,
            SLURM_ARRAY_TASK_STEP=1, SLURM_CPUS_PER_TASK=2, RIO10_DATA=self.world,
            RIO10_SPLIT="val test", RIO10_GROUND_TRUTH=self.truth, RIO10_OUT_DIR=out_dir, **extra)
        return run(["bash", str(SLURM / "stats_shards.sbatch")], env)

    def test_slurm_array_tasks_and_merge_give_the_bytes_of_one_run(self):
        out, log = self.tmp / "slurm", self.tmp / "slurm.log"
        for task in (2, 0, 1):
            self.slurm_task(out, log, task, 3)
        self.assertEqual([shard_argument(c) for c in recorded_calls(log)], ["2/3", "0/3", "1/3"])
        self.assertEqual(sorted(p.name for p in out.iterdir()),
                         [f"stats.shard-{k}-of-3.txt" for k in range(3)])
        for k in range(3):
            header = (out / f"stats.shard-{k}-of-3.txt").read_text().splitlines()[0]
            self.assertEqual(header, f"# rio10 stats shard: {k}/3")
        merge_env = self.environment(log, RIO10_OUT_DIR=out, RIO10_SHARDS=3)
        run(["bash", str(SLURM / "stats_merge.sbatch")], merge_env)
        self.assertEqual((out / "stats.txt").read_bytes(), self.whole.read_bytes())

        # Without shard 1 the merge fails and names it.
        (out / "stats.txt").unlink()
        (out / "stats.shard-1-of-3.txt").unlink()
        failed = run(["bash", str(SLURM / "stats_merge.sbatch")], merge_env, check=False)
        self.assertNotEqual(failed.returncode, 0)
        self.assertIn("missing 1 of 3 shards: 1/3", failed.stderr)
        self.assertFalse((out / "stats.txt").exists())

    def test_slurm_task_ids_map_to_shards_in_reruns_and_arrays_from_one(self):
        out, log = self.tmp / "slurm-one", self.tmp / "slurm-one.log"
        for task in (1, 2, 3, 4):  # --array=1-4
            self.slurm_task(out, log, task, 4, first=1, RIO10_FAKE_ONLY=1, RIO10_FIRST_TASK=1)
        # A rerun of task 2 alone (--array=2) of a 4-shard run.
        self.slurm_task(out, log, 2, 1, first=2, RIO10_FAKE_ONLY=1, RIO10_SHARDS=4)
        calls = recorded_calls(log)
        self.assertEqual([shard_argument(c) for c in calls], ["0/4", "1/4", "2/4", "3/4", "2/4"])
        self.assertEqual(calls[0][:2], ["stats", "--data"])
        self.assertIn("--ground-truth", calls[0])
        self.assertEqual(calls[0][calls[0].index("--jobs") + 1], "2")
        self.assertEqual(calls[0][calls[0].index("--split") + 1:calls[0].index("--out")],
                         ["val", "test"])

    def test_submit_queues_the_array_and_a_merge_that_waits_for_it(self):
        fake = self.tmp / "fake-sbatch"
        fake.mkdir()
        log = self.tmp / "sbatch.log"
        (fake / "sbatch").write_text(
            "#!/bin/sh\nprintf '%s\\0' \"RIO10_SHARDS=$RIO10_SHARDS\" \"$@\" >> \"$SBATCH_LOG\"\n"
            "printf '\\n' >> \"$SBATCH_LOG\"\necho '4242;cluster1'\n")
        (fake / "sbatch").chmod(0o755)
        env = self.environment(log, SBATCH_LOG=log)
        env["PATH"] = f"{fake}:{env['PATH']}"
        result = run(["bash", str(SLURM / "submit_stats.sh"), "5", "--partition=cpu"], env)
        array, merge = recorded_calls(log)
        self.assertEqual(array[:3], ["RIO10_SHARDS=5", "--parsable", "--array=0-4"])
        self.assertEqual(array[3:], ["--partition=cpu", str(SLURM / "stats_shards.sbatch")])
        self.assertEqual(merge[0], "RIO10_SHARDS=5")
        self.assertIn("--dependency=afterok:4242", merge)
        self.assertEqual(merge[-1], str(SLURM / "stats_merge.sbatch"))
        self.assertIn("shards job 4242", result.stdout)
        bad = run(["bash", str(SLURM / "submit_stats.sh"), "0"], env, check=False)
        self.assertEqual(bad.returncode, 2)

    # --- Kubernetes ----------------------------------------------------------------------

    @staticmethod
    def job(path):
        (job,) = [d for d in yaml.safe_load_all(path.read_text()) if d and d["kind"] == "Job"]
        return job

    @staticmethod
    def container(job):
        (container,) = job["spec"]["template"]["spec"]["containers"]
        return container

    def pod_environment(self, container, log, **overrides):
        """The container's env as the pod sees it, with local paths instead of the mounts."""
        variables = {}
        for entry in container.get("env", []):
            if "value" in entry:
                variables[entry["name"]] = entry["value"]
            elif entry["valueFrom"].get("resourceFieldRef", {}).get("resource") == "limits.cpu":
                variables[entry["name"]] = container["resources"]["limits"]["cpu"]
        variables.update(overrides)
        return self.environment(log, **variables)

    def test_manifests_agree_on_n_and_the_output_volume(self):
        shards, merge = self.job(KUBERNETES / "stats-shards-job.yaml"), self.job(
            KUBERNETES / "stats-merge-job.yaml")
        self.assertEqual(shards["spec"]["completionMode"], "Indexed")
        env = {e["name"]: e.get("value") for e in self.container(shards)["env"]}
        merge_env = {e["name"]: e.get("value") for e in self.container(merge)["env"]}
        self.assertEqual(int(env["RIO10_SHARDS"]), shards["spec"]["completions"])
        self.assertEqual(merge_env["RIO10_SHARDS"], env["RIO10_SHARDS"])
        for job, variables in ((shards, env), (merge, merge_env)):
            spec = job["spec"]["template"]["spec"]
            mounts = {m["mountPath"]: m["name"] for m in self.container(job)["volumeMounts"]}
            claims = {v["name"]: v["persistentVolumeClaim"]["claimName"] for v in spec["volumes"]}
            self.assertEqual(claims[mounts[variables["RIO10_OUT_DIR"]]], "rio10-stats-out")
            self.assertEqual(spec["restartPolicy"], "Never")
        (pvc,) = yaml.safe_load_all((KUBERNETES / "stats-output-pvc.yaml").read_text())
        self.assertEqual(pvc["metadata"]["name"], "rio10-stats-out")
        self.assertIn("ReadWriteMany", pvc["spec"]["accessModes"])

    def test_indexed_job_pods_and_the_merge_job_give_the_bytes_of_one_run(self):
        shards, merge = self.job(KUBERNETES / "stats-shards-job.yaml"), self.job(
            KUBERNETES / "stats-merge-job.yaml")
        count = shards["spec"]["completions"]
        out, log = self.tmp / "k8s", self.tmp / "k8s.log"
        out.mkdir()
        container = self.container(shards)
        for index in reversed(range(count)):
            env = self.pod_environment(container, log, RIO10_DATA=self.world,
                                       RIO10_GROUND_TRUTH=self.truth, RIO10_OUT_DIR=out,
                                       JOB_COMPLETION_INDEX=index)
            run(container["command"] + container["args"], env)
        calls = recorded_calls(log)
        self.assertEqual([shard_argument(c) for c in calls],
                         [f"{k}/{count}" for k in reversed(range(count))])
        self.assertEqual(calls[0][calls[0].index("--split") + 1:calls[0].index("--out")],
                         ["val", "test"])
        self.assertEqual(calls[0][calls[0].index("--ground-truth") + 1], str(self.truth))
        merge_container = self.container(merge)
        run(merge_container["command"] + merge_container["args"],
            self.pod_environment(merge_container, log, RIO10_OUT_DIR=out))
        self.assertEqual((out / "stats.txt").read_bytes(), self.whole.read_bytes())

        # The manifest as shipped (no ground truth) passes no --ground-truth.
        plain_log = self.tmp / "k8s-plain.log"
        run(container["command"] + container["args"],
            self.pod_environment(container, plain_log, RIO10_FAKE_ONLY=1, JOB_COMPLETION_INDEX=3))
        (call,) = recorded_calls(plain_log)
        self.assertNotIn("--ground-truth", call)
        self.assertEqual(shard_argument(call), f"3/{count}")
        self.assertEqual(call[call.index("--data") + 1], "/data")


if __name__ == "__main__":
    unittest.main(verbosity=2)
