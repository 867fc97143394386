# The service is stateless: scale it by replicas (HPA below). Each pod computes on a bounded pool
# sized to its CPU limit (BRIDGE_DYNAMICS_WORKERS) and sheds load with 503 + Retry-After beyond
# its queue, so readiness drops while it is saturated and the Service routes to other pods.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: bridge-dynamics
  labels:
    app.kubernetes.io/name: bridge-dynamics
spec:
  replicas: 2
  revisionHistoryLimit: 5
  selector:
    matchLabels:
      app.kubernetes.io/name: bridge-dynamics
  strategy:
    type: RollingUpdate
    rollingUpdate:
      maxUnavailable: 0
      maxSurge: 1
  template:
    metadata:
      labels:
        app.kubernetes.io/name: bridge-dynamics
      annotations:
        prometheus.io/scrape: "true"
        prometheus.io/port: "8080"
        prometheus.io/path: /metrics
    spec:
      automountServiceAccountToken: false
      # preStop 5 s + at most deadline (30 s) of drain + 2 s = 37 s < 45 s: the service always
      # exits on its own after SIGTERM, whatever its clients do.
      terminationGracePeriodSeconds: 45
      securityContext:
        runAsNonRoot: true
        runAsUser: 65532
        runAsGroup: 65532
        fsGroup: 65532
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: bridge-dynamics
          image: bridge-dynamics:0.1.0
          imagePullPolicy: IfNotPresent
          args: ["--addr", "0.0.0.0:8080"]
          ports:
            - name: http
              containerPort: 8080
              protocol: TCP
          env:
            - name: BRIDGE_DYNAMICS_WORKERS
              value: "2"
            - name: BRIDGE_DYNAMICS_QUEUE
              value: "4"
            - name: BRIDGE_DYNAMICS_DEADLINE_SECS
              value: "30"
            - name: BRIDGE_DYNAMICS_BODY_LIMIT
              value: "1048576"
            # Memory (README, "Memory model"): 10 MB idle + 2 workers x 140 MB (2 M output
            # values at about 70 B each) + 256 MiB of answers in flight + 4096 connections x
            # 40 KB + 4 queued requests x 10 MB = about 800 MB at worst, under the 1 GiB limit.
            - name: BRIDGE_DYNAMICS_MAX_OUTPUT_VALUES
              value: "2000000"
            - name: BRIDGE_DYNAMICS_OUTPUT_BUDGET_MIB
              value: "256"
            - name: BRIDGE_DYNAMICS_MAX_CONNECTIONS
              value: "4096"
            - name: BRIDGE_DYNAMICS_HEADER_READ_TIMEOUT_SECS
              value: "10"
            - name: BRIDGE_DYNAMICS_IDLE_TIMEOUT_SECS
              value: "60"
            - name: BRIDGE_DYNAMICS_LOG_FORMAT
              value: json
            - name: RUST_LOG
              value: info
          resources:
            requests:
              cpu: "2"
              memory: 256Mi
            limits:
              cpu: "2"
              memory: 1Gi
          startupProbe:
            httpGet:
              path: /healthz
              port: http
            periodSeconds: 1
            failureThreshold: 30
          livenessProbe:
            httpGet:
              path: /healthz
              port: http
            periodSeconds: 10
            timeoutSeconds: 2
            failureThreshold: 3
          readinessProbe:
            httpGet:
              path: /readyz
              port: http
            periodSeconds: 5
            timeoutSeconds: 2
            failureThreshold: 2
          lifecycle:
            preStop:
              # Let the endpoints controller take the pod out of the Service before SIGTERM
              # (the image has no shell: a sleep action, Kubernetes >= 1.30). On SIGTERM the
              # service refuses new jobs and finishes the ones in flight.
              sleep:
                seconds: 5
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            privileged: false
            capabilities:
              drop: ["ALL"]
