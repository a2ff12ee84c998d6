# `rio10 stats` as a Kubernetes Indexed Job: pod K computes shard K/N of the frames
# (docs/CLUSTER.md). run_stats.sh applies it, waits, then applies stats-merge-job.yaml.
# Edit: the image, the two claims (the dataset, read-only; the output, ReadWriteMany: every
# pod writes its shard file there), RIO10_SPLIT / RIO10_GROUND_TRUTH, the resources, and N in
# both `completions` and RIO10_SHARDS (they must be equal).
apiVersion: batch/v1
kind: Job
metadata:
  name: rio10-stats-shards
  labels:
    app: rio10-stats
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  backoffLimit: 16
  template:
    metadata:
      labels:
        app: rio10-stats
    spec:
      restartPolicy: Never
      containers:
        - name: stats
          image: registry.example.org/rio10:latest  # an image with rio10 on PATH
          env:
            - name: RIO10_SHARDS
              value: "8"  # = completions
            - name: RIO10_DATA
              value: /data
            - name: RIO10_SPLIT
              value: val test
            - name: RIO10_GROUND_TRUTH
              value: ""  # e.g. /data/hidden/test_gt.txt for the test split's poses
            - name: RIO10_OUT_DIR
              value: /out
            - name: RIO10_JOBS
              valueFrom:
                resourceFieldRef:
                  resource: limits.cpu
          # JOB_COMPLETION_INDEX (0..completions-1) is set by the Job controller.
          command: ["/bin/sh", "-c"]
          args:
            - >-
              exec rio10 stats --data "$RIO10_DATA" --split $RIO10_SPLIT
              --out "$RIO10_OUT_DIR/stats.txt"
              --shard "$JOB_COMPLETION_INDEX/$RIO10_SHARDS" --jobs "$RIO10_JOBS"
              ${RIO10_GROUND_TRUTH:+--ground-truth "$RIO10_GROUND_TRUTH"}
          resources:
            requests:
              cpu: "2"
              memory: 8Gi
            limits:
              cpu: "2"
              memory: 8Gi
          volumeMounts:
            - name: data
              mountPath: /data
              readOnly: true
            - name: out
              mountPath: /out
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: rio10-data
            readOnly: true
        - name: out
          persistentVolumeClaim:
            claimName: rio10-stats-out
