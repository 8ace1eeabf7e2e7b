# shaded on Kubernetes: a Deployment of stateless pods behind a Service, a PodDisruptionBudget,
# and an autoscaler. Each pod runs SHADED_WORKERS uvicorn worker processes, each with its own GL
# context. docs/deploy.md has the whole story.
#   scripts/container.sh build         # or: docker build -t shaded:0.1.0 .
#   (load the image into the cluster's nodes or push it to your registry, then)
#   kubectl apply -f deploy/kubernetes.yaml
#   kubectl apply -f deploy/hpa-queue-depth.yaml    # optional: scale on the render queue (below)
#
# Scaling: the HorizontalPodAutoscaler here follows CPU, which metrics-server alone provides and
# which tracks load while llvmpipe rasterises on the CPU. The better signal is the render queue:
# /metrics exports shaded_render_queue_depth (renders waiting, summed over a pod's workers), which
# rises before latency does and still means something on GPU nodes, where CPU stays low while
# requests wait. deploy/hpa-queue-depth.yaml replaces this autoscaler (same name) with one on that
# metric, served to the autoscaler by prometheus-adapter.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: shaded
  labels: {app: shaded}
spec:
  replicas: 2
  revisionHistoryLimit: 5
  strategy:
    type: RollingUpdate
    # A new pod takes traffic only once /readyz renders; none is taken away before.
    rollingUpdate: {maxSurge: 1, maxUnavailable: 0}
  selector:
    matchLabels: {app: shaded}
  template:
    metadata:
      labels: {app: shaded}
      annotations:
        prometheus.io/scrape: "true"
        prometheus.io/port: "8000"
        prometheus.io/path: /metrics
    spec:
      automountServiceAccountToken: false   # the service never talks to the API server
      enableServiceLinks: false
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001      # the image's user
        runAsGroup: 10001
        fsGroup: 10001
        seccompProfile: {type: RuntimeDefault}
      terminationGracePeriodSeconds: 40     # longer than SHADED_RENDER_TIMEOUT_S: renders in flight finish
      topologySpreadConstraints:
        - maxSkew: 1
          topologyKey: kubernetes.io/hostname
          whenUnsatisfiable: ScheduleAnyway
          labelSelector:
            matchLabels: {app: shaded}
      containers:
        - name: shaded
          # A versioned tag, present on the node or pulled once: never a pull per start.
          image: shaded:0.1.0
          imagePullPolicy: IfNotPresent
          ports:
            - {name: http, containerPort: 8000}
          env:
            - {name: SHADED_PORT, value: "8000"}      # the containerPort above; the image's HEALTHCHECK reads it too
            - {name: SHADED_WORKERS, value: "2"}
            - {name: SHADED_QUEUE_SIZE, value: "8"}
            - {name: SHADED_RENDER_TIMEOUT_S, value: "30"}
            - {name: SHADED_MAX_REQUESTS_PER_WORKER, value: "50000"}
          # Memory is admitted like time (docs/operations.md, "Memory"): the pod's limit, read from its
          # cgroup, less 2 workers × (200 MiB baseline + 896 MiB of cache budgets), 2 × 110 MiB of
          # validation workers, 60 MiB of supervisor and 10 % headroom leaves 1,214 MiB for requests in
          # flight at 4 GiB: room for the largest body (64 MiB of inline arrays: 840 MiB at its peak)
          # or a 4096² frame with 4× multisampling (1,080 MiB) alone, and for many small ones at once.
          # At 3 GiB it would leave 292 MiB, and such requests would be refused as too large (422).
          # Changing SHADED_WORKERS or a cache budget moves the in-flight share by the same arithmetic.
          resources:
            requests: {cpu: "2", memory: 2Gi}
            limits: {memory: 4Gi}
            # On GPU nodes (NVIDIA device plugin), add: limits: {nvidia.com/gpu: 1}, and on clusters
            # with several runtimes, runtimeClassName: nvidia in the pod spec. The image asks the
            # NVIDIA toolkit for the "graphics" driver capability (EGL).
          startupProbe:             # the first GL context and shader compiles: up to a minute
            httpGet: {path: /healthz, port: http}
            periodSeconds: 2
            failureThreshold: 30
          readinessProbe:           # a 1×1 render through the queue; /readyz allows it 10 s
            httpGet: {path: /readyz, port: http}
            periodSeconds: 5
            timeoutSeconds: 11
            failureThreshold: 2
          livenessProbe:            # fails only when render threads have hung past recovery
            httpGet: {path: /healthz, port: http}
            periodSeconds: 10
            timeoutSeconds: 5
            failureThreshold: 3
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            runAsNonRoot: true
            capabilities: {drop: [ALL]}
          # The only paths written: /tmp (`shaded serve` makes the workers' shared Prometheus
          # multiprocess directory there, afresh at each start) and Mesa's shader cache (the
          # image's MESA_SHADER_CACHE_DIR, bounded by MESA_SHADER_CACHE_MAX_SIZE=64M).
          volumeMounts:
            - {name: tmp, mountPath: /tmp}
            - {name: cache, mountPath: /var/cache/shaded}
      volumes:
        - name: tmp
          emptyDir: {sizeLimit: 64Mi}
        - name: cache
          emptyDir: {sizeLimit: 256Mi}
---
apiVersion: v1
kind: Service
metadata:
  name: shaded
  labels: {app: shaded}
spec:
  selector: {app: shaded}
  ports:
    - {name: http, port: 80, targetPort: http}
---
# Voluntary disruptions (node drains, upgrades) take one pod at a time; a pod that is not ready
# anyway may always be evicted, so a broken pod never blocks a drain.
apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: shaded
  labels: {app: shaded}
spec:
  maxUnavailable: 1
  unhealthyPodEvictionPolicy: AlwaysAllow
  selector:
    matchLabels: {app: shaded}
---
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: shaded
  labels: {app: shaded}
spec:
  scaleTargetRef:
    apiVersion: apps/v1
    kind: Deployment
    name: shaded
  minReplicas: 2
  maxReplicas: 10
  metrics:
    - type: Resource
      resource:
        name: cpu
        target: {type: Utilization, averageUtilization: 70}
  behavior:
    scaleDown:
      stabilizationWindowSeconds: 300
