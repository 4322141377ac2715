apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: graspd
  labels:
    app.kubernetes.io/name: graspd
spec:
  scaleTargetRef:
    apiVersion: apps/v1
    kind: Deployment
    name: graspd
  minReplicas: 2
  maxReplicas: 10
  metrics:
    - type: Resource
      resource:
        name: cpu
        target:
          type: Utilization
          # Of the 2-core request: a replica at 70 % serves most of its plans/s without queueing
          # at the admission limit.
          averageUtilization: 70
  behavior:
    scaleDown:
      stabilizationWindowSeconds: 300
