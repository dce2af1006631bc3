# The paper's scale on Kubernetes: an Indexed Job, one pod per shard of the
# closed-loop evaluation, then a Job that merges the shards.
#
#   kubectl apply -f deploy/k8s/lab2car-sim-job.yaml        # creates the PVC and the shards' Job
#   kubectl wait --for=condition=complete --timeout=6h job/lab2car-sim
#   kubectl apply -f deploy/k8s/lab2car-sim-merge.yaml
#
# lab2car-sim reads its shard from JOB_COMPLETION_INDEX (set by Kubernetes
# for an Indexed Job) of L2C_SHARDS (set below: keep it equal to
# completions) when no --shard is given. The image holds the release binary
# at /usr/local/bin/lab2car-sim (e.g. `cargo build --release -p lab2car-sim`
# copied into a Debian image); replace IMAGE.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: lab2car-sim-results
spec:
  accessModes: ["ReadWriteMany"]
  resources:
    requests:
      storage: 1Gi
---
apiVersion: batch/v1
kind: Job
metadata:
  name: lab2car-sim
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  backoffLimitPerIndex: 1
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: IMAGE
          command: ["lab2car-sim", "--scenarios", "2015", "--threads", "8", "--out", "/results"]
          env:
            - name: L2C_SHARDS
              value: "8"
          resources:
            requests:
              cpu: "8"
          volumeMounts:
            - name: results
              mountPath: /results
      volumes:
        - name: results
          persistentVolumeClaim:
            claimName: lab2car-sim-results
