# shaded on Kubernetes: a Deployment of stateless pods behind a Service, scaled by an HPA.
# Each pod runs SHADED_WORKERS uvicorn worker processes, each with its own GL context.
#   kubectl apply -f deploy/kubernetes.yaml
apiVersion: apps/v1
kind: Deployment
metadata:
  name: shaded
  labels: {app: shaded}
spec:
  replicas: 2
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
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
      terminationGracePeriodSeconds: 40
      containers:
        - name: shaded
          image: shaded:latest
          ports:
            - {name: http, containerPort: 8000}
          env:
            - {name: SHADED_WORKERS, value: "2"}
            - {name: SHADED_QUEUE_SIZE, value: "8"}
            - {name: SHADED_RENDER_TIMEOUT_S, value: "30"}
            - {name: SHADED_MAX_REQUESTS_PER_WORKER, value: "50000"}
          resources:
            requests: {cpu: "2", memory: 1Gi}
            limits: {memory: 3Gi}
            # On GPU nodes (NVIDIA device plugin), add: limits: {nvidia.com/gpu: 1}
          readinessProbe:
            httpGet: {path: /readyz, port: http}
            periodSeconds: 5
            timeoutSeconds: 11
            failureThreshold: 2
          livenessProbe:
            httpGet: {path: /healthz, port: http}
            initialDelaySeconds: 20
            periodSeconds: 10
            timeoutSeconds: 5
            failureThreshold: 3
          securityContext:
            allowPrivilegeEscalation: false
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
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: shaded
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
