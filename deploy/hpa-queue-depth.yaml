# Scale shaded on its render queue instead of CPU. Applied after deploy/kubernetes.yaml, this
# autoscaler replaces the CPU one there (same name):
#   kubectl apply -f deploy/hpa-queue-depth.yaml
#
# The metric: shaded_render_queue_depth, a gauge on every pod's /metrics: renders waiting in the
# pod's queues, summed over its worker processes. It rises as soon as requests arrive faster than
# the pod renders, before latency shows it, and it means the same on CPU (llvmpipe) and GPU nodes.
#
# It reaches the autoscaler through the custom metrics API, which prometheus-adapter serves from a
# Prometheus that scrapes the pods (the Deployment's prometheus.io/* annotations, with the usual
# relabelling that keeps the namespace and pod labels). The adapter's rule (its config.yaml, or
# the `rules.custom` value of its Helm chart):
#
#   rules:
#     - seriesQuery: 'shaded_render_queue_depth{namespace!="",pod!=""}'
#       resources:
#         overrides:
#           namespace: {resource: namespace}
#           pod: {resource: pod}
#       name: {as: shaded_render_queue_depth}
#       metricsQuery: 'sum(avg_over_time(<<.Series>>{<<.LabelMatchers>>}[1m])) by (<<.GroupBy>>)'
#
# Check it before applying this file:
#   kubectl get --raw "/apis/custom.metrics.k8s.io/v1beta1/namespaces/default/pods/*/shaded_render_queue_depth"
# Without the adapter this autoscaler cannot read its metric and holds the replica count.
#
# The target: 2 renders waiting per pod, on average over a minute. A pod with SHADED_WORKERS=2
# then has about one render waiting behind each render in progress, so a request waits about one
# render time; the queue itself answers 503 only at SHADED_QUEUE_SIZE (8) waiting per worker.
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
    - type: Pods
      pods:
        metric:
          name: shaded_render_queue_depth
        target:
          type: AverageValue
          averageValue: "2"
  behavior:
    scaleUp:
      stabilizationWindowSeconds: 0
      policies:
        - {type: Pods, value: 2, periodSeconds: 30}
    scaleDown:
      stabilizationWindowSeconds: 300
      policies:
        - {type: Pods, value: 1, periodSeconds: 60}
