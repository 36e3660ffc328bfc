# The merge after eval-shards.yaml's Indexed Job has completed (docs/cluster.md): the shards'
# results as one run's table (the pod's log), CSV and JSON (in the results volume). It needs no
# GPU. Not run here: no cluster was available (tests/cluster/test_kubernetes_manifests.py checks it).
apiVersion: batch/v1
kind: Job
metadata:
  name: cogstereo-eval-merge
spec:
  completions: 1
  backoffLimit: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: registry.example.com/cogstereo-vk:latest
          command: ["cogstereo", "eval", "--merge", "/results/run1",
                    "--csv", "/results/run1/merged.csv", "--json", "/results/run1/merged.json"]
          volumeMounts:
            - {name: results, mountPath: /results}
      volumes:
        - name: results
          persistentVolumeClaim: {claimName: cogstereo-results}
