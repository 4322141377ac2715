# REST: a ClusterIP Service; kube-proxy balances per connection, and HTTP/1.1 clients that pool
# connections spread over replicas as they open them.
apiVersion: v1
kind: Service
metadata:
  name: graspd
  labels:
    app.kubernetes.io/name: graspd
spec:
  selector:
    app.kubernetes.io/name: graspd
  ports:
    - name: http
      port: 8080
      targetPort: http
---
# gRPC: headless, so DNS returns every ready pod and clients balance per request over them
# (`dns:///graspd-grpc.<namespace>.svc.cluster.local:50051` with the `round_robin` policy).
# Through a ClusterIP one long-lived HTTP/2 connection would pin all of a client's requests to
# one pod.
apiVersion: v1
kind: Service
metadata:
  name: graspd-grpc
  labels:
    app.kubernetes.io/name: graspd
spec:
  clusterIP: None
  selector:
    app.kubernetes.io/name: graspd
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
      appProtocol: kubernetes.io/h2c
