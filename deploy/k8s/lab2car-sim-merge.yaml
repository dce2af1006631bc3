# The merge step of deploy/k8s/lab2car-sim-job.yaml (apply once that Job is
# complete): Tables I and II of the whole run in /results/merged on the PVC.
apiVersion: batch/v1
kind: Job
metadata:
  name: lab2car-sim-merge
spec:
  backoffLimit: 1
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: IMAGE
          command: ["sh", "-c", "lab2car-sim merge --out /results/merged /results/runs-shard-*-of-8.csv"]
          volumeMounts:
            - name: results
              mountPath: /results
      volumes:
        - name: results
          persistentVolumeClaim:
            claimName: lab2car-sim-results
