# An action surface as a Kubernetes indexed Job: one shard per completion index, written
# to a shared volume; a second Job (or any pod) merges them:
#   bristle merge /data/surface.csv /data/shards/surface_*.csv
# (An example, not run by the tests; the image is any image with the bristle binary.)
apiVersion: batch/v1
kind: Job
metadata:
  name: bristle-surface
spec:
  completions: 64          # N shards
  parallelism: 16
  completionMode: Indexed  # JOB_COMPLETION_INDEX = 0..N-1 in each pod
  backoffLimit: 4          # a failed shard leaves no file; its rerun is safe
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: registry.example.org/bristle:latest
          command: ["/bin/sh", "-c"]
          args:
            - >-
              mkdir -p /data/shards &&
              bristle surface --params /data/tire.toml
              --sx -0.5:0.5:1001 --sy -0.5:0.5:1001 --gamma-deg -6:6:13
              --engine cpu --quiet
              --shard "$((JOB_COMPLETION_INDEX + 1))/64"
              --out "/data/shards/surface_$((JOB_COMPLETION_INDEX + 1)).csv"
          resources:
            requests: {cpu: "8", memory: "1Gi"}
          volumeMounts:
            - {name: data, mountPath: /data}
      volumes:
        - name: data
          persistentVolumeClaim: {claimName: bristle-data}
