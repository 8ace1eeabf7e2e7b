# shaded batch on Kubernetes: an Indexed Job of N pods, each rendering one shard of the scenes in
# /data/in into /data/out on a shared volume. docs/batch.md has the whole story.
#   kubectl apply -f deploy/batch-job.yaml       # the claim, then the Job
#   (copy the scenes to /data/in on the claim: a folder of *.json, or one .jsonl or grid file
#    given in place of /data/in below; e.g. kubectl cp into a pod that mounts it)
#   kubectl wait --for=condition=complete job/shaded-batch --timeout=24h
#
# Each pod gets JOB_COMPLETION_INDEX from Kubernetes; `--shards 4` makes it shard INDEX of 4 (the
# scenes whose index among the sorted names is INDEX mod 4). --shards, completions and parallelism
# are one number: change them together. Each shard writes its own manifest
# (/data/out/manifest.shard-I-of-4.jsonl); a pod that is restarted resumes from it and renders
# only what is missing, changed or failed.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: shaded-batch-data
  labels: {app: shaded-batch}
spec:
  # Shards run on several nodes at once: the volume must be mountable by all of them (NFS, CephFS,
  # EFS, Filestore, …). On a one-node cluster ReadWriteOnce does.
  accessModes: [ReadWriteMany]
  resources:
    requests: {storage: 20Gi}
---
apiVersion: batch/v1
kind: Job
metadata:
  name: shaded-batch
  labels: {app: shaded-batch}
spec:
  completionMode: Indexed
  completions: 4
  parallelism: 4
  # An index whose pod died (evicted, OOM-killed, its node lost) is retried alone, and its new pod
  # resumes from its manifest; other indexes carry on.
  backoffLimitPerIndex: 3
  podFailurePolicy:
    rules:
      # Exit 1: scenes failed (their errors are in the manifest). Rendering them again fails the
      # same way, so the index is failed, not retried.
      - action: FailIndex
        onExitCodes: {containerName: shaded-batch, operator: In, values: [1]}
      # Exit 2: a usage error (a missing input, a bad --shards), the same in every pod.
      - action: FailJob
        onExitCodes: {containerName: shaded-batch, operator: In, values: [2]}
      # Preempted or drained: retried without counting against the index's backoff.
      - action: Ignore
        onPodConditions: [{type: DisruptionTarget}]
  ttlSecondsAfterFinished: 86400
  template:
    metadata:
      labels: {app: shaded-batch}
    spec:
      restartPolicy: Never          # a retry is a new pod (what backoffLimitPerIndex counts)
      automountServiceAccountToken: false   # the batch never talks to the API server
      enableServiceLinks: false
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001      # the image's user
        runAsGroup: 10001
        fsGroup: 10001        # the claim's files are the image user's group
        fsGroupChangePolicy: OnRootMismatch   # no walk of a large volume at each start
        seccompProfile: {type: RuntimeDefault}
      # A SIGTERM (deletion, preemption) stops the render processes; the manifest keeps every line
      # written, and the retry resumes.
      terminationGracePeriodSeconds: 30
      containers:
        - name: shaded-batch
          image: shaded:0.1.0
          imagePullPolicy: IfNotPresent
          # --processes: one render process (and GL context) per CPU requested below.
          command: [shaded, batch, /data/in, -o, /data/out, --shards, "4", --processes, "2"]
          resources:
            requests: {cpu: "2", memory: 2Gi}
            limits: {memory: 4Gi}
            # On GPU nodes (NVIDIA device plugin): limits: {nvidia.com/gpu: 1}, as in kubernetes.yaml.
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            runAsNonRoot: true
            capabilities: {drop: [ALL]}
          # Written: /tmp, Mesa's shader cache (the image's MESA_SHADER_CACHE_DIR) and the claim.
          volumeMounts:
            - {name: tmp, mountPath: /tmp}
            - {name: cache, mountPath: /var/cache/shaded}
            - {name: data, mountPath: /data}
      volumes:
        - name: tmp
          emptyDir: {sizeLimit: 64Mi}
        - name: cache
          emptyDir: {sizeLimit: 256Mi}
        - name: data
          persistentVolumeClaim: {claimName: shaded-batch-data}
