"""The Kubernetes manifests: valid against the API schemas, hardened, and in step with the image.

tests/test_ops_container.py runs the image the way these manifests do (read-only root, writable
mounts at the same two paths, no capabilities); here the manifests themselves are held to the
Dockerfile, the settings, the metrics and pyproject's version.
"""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest
import yaml

from support import dockerfile

ROOT = Path(__file__).resolve().parents[1]
MANIFEST = ROOT / "deploy" / "kubernetes.yaml"
QUEUE_HPA = ROOT / "deploy" / "hpa-queue-depth.yaml"


def _validator() -> str:
    exe = Path(sys.executable).with_name("kubernetes-validate")
    found = str(exe) if exe.exists() else shutil.which("kubernetes-validate")
    assert found, "kubernetes-validate is not installed (it comes with the test extra)"
    return found


def _validate(*paths: Path) -> subprocess.CompletedProcess:
    return subprocess.run([_validator(), "--strict", *map(str, paths)], capture_output=True, text=True)


def _by_kind(path: Path) -> dict[str, dict]:
    docs = [d for d in yaml.safe_load_all(path.read_text()) if d]
    by_kind = {d["kind"]: d for d in docs}
    assert len(by_kind) == len(docs), "one object of each kind"
    return by_kind


@pytest.fixture(scope="module")
def objects() -> dict[str, dict]:
    return _by_kind(MANIFEST)


@pytest.fixture(scope="module")
def pod(objects) -> dict:
    return objects["Deployment"]["spec"]["template"]


@pytest.fixture(scope="module")
def container(pod) -> dict:
    (c,) = pod["spec"]["containers"]
    return c


def test_manifests_validate_strictly():
    r = _validate(MANIFEST, QUEUE_HPA)
    assert r.returncode == 0, r.stdout + r.stderr
    assert r.stdout.count("passed") == 5, r.stdout


@pytest.mark.parametrize("fault, expected", [
    # Kubernetes itself would drop a misspelt field without a word: only --strict catches it.
    (("readOnlyRootFilesystem: true", "readOnlyRootFileSystem: true"), "readOnlyRootFileSystem"),
    (("replicas: 2", "replicas: two"), "replicas"),
])
def test_validation_fails_on_a_broken_manifest(tmp_path, fault, expected):
    text = MANIFEST.read_text()
    assert text.count(fault[0]) == 1
    broken = tmp_path / "kubernetes.yaml"
    broken.write_text(text.replace(*fault))
    r = _validate(broken)
    assert r.returncode != 0 and expected in r.stdout + r.stderr, r.stdout + r.stderr


def test_pod_is_hardened(pod, container):
    spec = pod["spec"]
    ctx = spec["securityContext"]
    uid = dockerfile.runtime().args("USER")[-1].split(":")[0]
    assert ctx["runAsNonRoot"] is True and str(ctx["runAsUser"]) == uid
    assert ctx["seccompProfile"] == {"type": "RuntimeDefault"}
    assert spec["automountServiceAccountToken"] is False
    c = container["securityContext"]
    assert c["readOnlyRootFilesystem"] is True
    assert c["allowPrivilegeEscalation"] is False
    assert c["capabilities"] == {"drop": ["ALL"]}


def test_what_the_image_writes_is_on_empty_dirs(pod, container):
    """The image writes to /tmp and its Mesa cache directory (the Dockerfile's VOLUME), nothing else."""
    env = dockerfile.image_env()
    cache = os.path.dirname(env["MESA_SHADER_CACHE_DIR"])
    assert env["XDG_CACHE_HOME"] == cache
    assert f'["{cache}"]' in dockerfile.runtime().args("VOLUME")
    volumes = {v["name"]: v for v in pod["spec"]["volumes"]}
    mounts = {m["mountPath"]: m["name"] for m in container["volumeMounts"]}
    assert set(mounts) == {"/tmp", cache}
    for name in mounts.values():
        assert "sizeLimit" in volumes[name]["emptyDir"], f"{name}: an emptyDir bounded in bytes"


def test_image_pull_policy_and_version(container):
    assert container["imagePullPolicy"] == "IfNotPresent"
    name, _, tag = container["image"].rpartition(":")
    version = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]
    assert name.endswith("shaded") and tag == version, "a versioned tag, the one scripts/container.sh builds"


def test_probes_ports_and_settings(objects, pod, container):
    assert container["readinessProbe"]["httpGet"]["path"] == "/readyz"
    assert container["livenessProbe"]["httpGet"]["path"] == "/healthz"
    (port,) = container["ports"]
    env = {e["name"]: e["value"] for e in container["env"]}
    assert int(env["SHADED_PORT"]) == port["containerPort"] == int(pod["metadata"]["annotations"]["prometheus.io/port"])
    for probe in ("startupProbe", "readinessProbe", "livenessProbe"):
        assert container[probe]["httpGet"]["port"] in (port["name"], port["containerPort"])
    from app.settings import Settings
    assert all(n.removeprefix("SHADED_").lower() in Settings.model_fields for n in env)
    assert {"cpu", "memory"} <= set(container["resources"]["requests"])
    dep = objects["Deployment"]
    assert dep["spec"]["selector"]["matchLabels"].items() <= pod["metadata"]["labels"].items()
    svc = objects["Service"]["spec"]
    assert svc["selector"].items() <= pod["metadata"]["labels"].items()
    assert svc["ports"][0]["targetPort"] in (port["name"], port["containerPort"])
    # Renders in flight finish before the kubelet kills the pod.
    assert pod["spec"]["terminationGracePeriodSeconds"] > float(env["SHADED_RENDER_TIMEOUT_S"])


def test_disruption_budget_leaves_pods_serving(objects, pod):
    pdb = objects["PodDisruptionBudget"]["spec"]
    assert pdb["selector"]["matchLabels"].items() <= pod["metadata"]["labels"].items()
    hpa = objects["HorizontalPodAutoscaler"]["spec"]
    assert pdb["maxUnavailable"] < hpa["minReplicas"] <= objects["Deployment"]["spec"]["replicas"]


def test_autoscalers_target_the_deployment_and_the_queue_metric(objects):
    from app import metrics

    dep = objects["Deployment"]["metadata"]["name"]
    cpu = objects["HorizontalPodAutoscaler"]
    queue = _by_kind(QUEUE_HPA)["HorizontalPodAutoscaler"]
    # Same name: applying the queue-depth autoscaler replaces the CPU one instead of fighting it.
    assert queue["metadata"]["name"] == cpu["metadata"]["name"]
    for hpa in (cpu, queue):
        spec = hpa["spec"]
        assert spec["scaleTargetRef"] == {"apiVersion": "apps/v1", "kind": "Deployment", "name": dep}
        assert 1 <= spec["minReplicas"] <= spec["maxReplicas"]
    (metric,) = queue["spec"]["metrics"]
    assert metric["type"] == "Pods"
    name = metric["pods"]["metric"]["name"]
    assert name == metrics.QUEUE_DEPTH._name == "shaded_render_queue_depth"
    # The prometheus-adapter rule in the file's comments exports the metric under that name.
    assert f"seriesQuery: '{name}{{" in QUEUE_HPA.read_text() and f"as: {name}" in QUEUE_HPA.read_text()


def test_batch_job_validates_strictly_and_runs_like_the_deployment(pod, container):
    """deploy/batch-job.yaml: valid against the API schemas, an Indexed Job whose --shards is its
    completions, its pods hardened and writing exactly where the Deployment's do, plus the claim."""
    path = ROOT / "deploy" / "batch-job.yaml"
    r = _validate(path)
    assert r.returncode == 0, r.stdout + r.stderr
    assert r.stdout.count("passed") == 2, r.stdout
    objects = _by_kind(path)
    job = objects["Job"]["spec"]
    assert job["completionMode"] == "Indexed" and job["completions"] == job["parallelism"] >= 2
    spec = job["template"]["spec"]
    (c,) = spec["containers"]
    cmd = c["command"]
    assert cmd[:5] == ["shaded", "batch", "/data/in", "-o", "/data/out"]
    assert int(cmd[cmd.index("--shards") + 1]) == job["completions"]
    assert int(cmd[cmd.index("--processes") + 1]) <= float(c["resources"]["requests"]["cpu"])
    # The same hardening as the service's pods, and the same writable paths, plus the data volume.
    assert {k: v for k, v in spec["securityContext"].items() if k != "fsGroupChangePolicy"} == pod["spec"]["securityContext"]
    assert c["securityContext"] == container["securityContext"]
    assert spec["automountServiceAccountToken"] is False and spec["restartPolicy"] == "Never"
    assert c["image"] == container["image"] and c["imagePullPolicy"] == container["imagePullPolicy"]
    volumes = {v["name"]: v for v in spec["volumes"]}
    mounts = {m["mountPath"]: m["name"] for m in c["volumeMounts"]}
    service_mounts = {m["mountPath"]: m["name"] for m in container["volumeMounts"]}
    service_volumes = {v["name"]: v for v in pod["spec"]["volumes"]}
    assert set(mounts) == set(service_mounts) | {"/data"}
    for path_, name in service_mounts.items():
        assert volumes[mounts[path_]]["emptyDir"] == service_volumes[name]["emptyDir"]
    claim = objects["PersistentVolumeClaim"]
    assert volumes[mounts["/data"]]["persistentVolumeClaim"]["claimName"] == claim["metadata"]["name"]
    assert "ReadWriteMany" in claim["spec"]["accessModes"]     # shards on several nodes share it
    assert {"cpu", "memory"} <= set(c["resources"]["requests"]) and "memory" in c["resources"]["limits"]
    # Exit 1 (scenes failed: the same again on a retry) fails the index; exit 2 (usage) the Job.
    rules = {rule["action"]: rule for rule in job["podFailurePolicy"]["rules"]}
    assert rules["FailIndex"]["onExitCodes"]["values"] == [1] and rules["FailJob"]["onExitCodes"]["values"] == [2]
    assert job["backoffLimitPerIndex"] >= 1
