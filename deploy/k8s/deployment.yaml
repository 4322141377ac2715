apiVersion: apps/v1
kind: Deployment
metadata:
  name: graspd
  labels:
    app.kubernetes.io/name: graspd
spec:
  replicas: 3
  selector:
    matchLabels:
      app.kubernetes.io/name: graspd
  strategy:
    type: RollingUpdate
    rollingUpdate:
      maxUnavailable: 0
      maxSurge: 1
  template:
    metadata:
      labels:
        app.kubernetes.io/name: graspd
      annotations:
        prometheus.io/scrape: "true"
        prometheus.io/port: "8080"
        prometheus.io/path: /metrics
    spec:
      # preStop (5 s) + graspd's shutdown delay (2 s) + drain (35 s, ≥ the 30 s request
      # timeout), with margin.
      terminationGracePeriodSeconds: 45
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: graspd
          # The image of docker/Dockerfile (or docker/build.sh), pushed to your registry.
          image: registry.example.invalid/graspd:0.1.0
          imagePullPolicy: IfNotPresent
          envFrom:
            - configMapRef:
                name: graspd
          ports:
            - name: http
              containerPort: 8080
            - name: grpc
              containerPort: 50051
          # Sized from docs/DEPLOY.md: one replica plans on 2 cores; its RSS stays well under
          # the memory request under full load.
          resources:
            requests:
              cpu: "2"
              memory: 256Mi
            limits:
              cpu: "2"
              memory: 512Mi
          # The model loads before either transport reports ready.
          startupProbe:
            httpGet:
              path: /readyz
              port: http
            periodSeconds: 2
            failureThreshold: 60
          # gRPC health (grpc.health.v1, whole server) mirrors /readyz.
          readinessProbe:
            grpc:
              port: 50051
            periodSeconds: 2
            failureThreshold: 1
            successThreshold: 1
          livenessProbe:
            httpGet:
              path: /healthz
              port: http
            periodSeconds: 10
            timeoutSeconds: 3
            failureThreshold: 3
          lifecycle:
            # Endpoints and kube-proxy rules are updated asynchronously after the pod is marked
            # terminating: keep serving normally until they have dropped this pod.
            preStop:
              exec:
                command: ["sleep", "5"]
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
