# primesh-server on Kubernetes: one replica (the embedded SQLite store lives on a
# ReadWriteOnce volume, hence the Recreate strategy), gRPC health probes, a ClusterIP Service.
#   kubectl apply -f deploy/k8s/primesh.yaml       (or: podman kube play deploy/k8s/primesh.yaml)
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: primesh-data
spec:
  accessModes: ["ReadWriteOnce"]
  resources:
    requests:
      storage: 20Gi
---
apiVersion: apps/v1
kind: Deployment
metadata:
  name: primesh
  labels:
    app: primesh
spec:
  replicas: 1
  strategy:
    type: Recreate
  selector:
    matchLabels:
      app: primesh
  template:
    metadata:
      labels:
        app: primesh
    spec:
      terminationGracePeriodSeconds: 30
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
      containers:
        - name: primesh
          image: localhost/primesh:dev
          imagePullPolicy: IfNotPresent
          env:
            - name: PRIMESH_PORT
              value: "50051"
            - name: PRIMESH_METRICS_PORT
              value: "9464"
            - name: PRIMESH_WORKERS
              value: "1"
          ports:
            - name: grpc
              containerPort: 50051
            - name: metrics
              containerPort: 9464
          readinessProbe:
            grpc:
              port: 50051
            periodSeconds: 5
          livenessProbe:
            grpc:
              port: 50051
            initialDelaySeconds: 10
            periodSeconds: 10
            failureThreshold: 3
          resources:
            requests:
              cpu: "1"
              memory: 1Gi
            limits:
              cpu: "2"
              memory: 4Gi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: data
              mountPath: /var/lib/primesh
            - name: tmp
              mountPath: /tmp
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: primesh-data
        - name: tmp
          emptyDir: {}
---
apiVersion: v1
kind: Service
metadata:
  name: primesh
spec:
  selector:
    app: primesh
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
      appProtocol: grpc
    - name: metrics
      port: 9464
      targetPort: metrics
