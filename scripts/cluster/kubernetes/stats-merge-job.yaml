# Merges the shard files of stats-shards-job.yaml into /out/stats.txt (docs/CLUSTER.md).
# Apply it once that Job is complete (run_stats.sh does); RIO10_SHARDS and the image and
# output claim as there.
apiVersion: batch/v1
kind: Job
metadata:
  name: rio10-stats-merge
  labels:
    app: rio10-stats
spec:
  backoffLimit: 0
  template:
    metadata:
      labels:
        app: rio10-stats
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: registry.example.org/rio10:latest
          env:
            - name: RIO10_SHARDS
              value: "8"
            - name: RIO10_OUT_DIR
              value: /out
          command: ["/bin/sh", "-c"]
          args:
            - >-
              exec rio10 stats --out "$RIO10_OUT_DIR/stats.txt"
              --merge "$RIO10_OUT_DIR"/stats.shard-*-of-"$RIO10_SHARDS".txt
          resources:
            requests:
              cpu: "1"
              memory: 2Gi
          volumeMounts:
            - name: out
              mountPath: /out
      volumes:
        - name: out
          persistentVolumeClaim:
            claimName: rio10-stats-out
