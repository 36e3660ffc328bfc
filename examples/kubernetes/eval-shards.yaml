# cogstereo eval over a dataset as a Kubernetes Indexed Job (docs/cluster.md): pod i runs shard
# $JOB_COMPLETION_INDEX of `completions`, one GPU each, keeping its scenes' results in the
# shared results volume. A pod that fails is retried, and reruns over the scenes it finished.
# When the Job is complete, eval-merge.yaml combines the shards into one run's table:
#   kubectl apply -f eval-shards.yaml
#   kubectl wait --for=condition=complete --timeout=24h job/cogstereo-eval
#   kubectl apply -f eval-merge.yaml
# The image is yours to build (the README's two set-up commands in a Debian 12 image); the
# volumes are claims on storage every node can mount: the dataset and weights read-only, the
# results read-write from many pods. Not run here: no cluster was available when it was written
# (tests/cluster/test_kubernetes_manifests.py checks its fields).
apiVersion: batch/v1
kind: Job
metadata:
  name: cogstereo-eval
spec:
  completionMode: Indexed
  completions: 8      # the number of shards: keep --shard's N below equal to it
  parallelism: 8
  backoffLimit: 16    # retries over all pods
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: eval
          image: registry.example.com/cogstereo-vk:latest
          command: ["/bin/sh", "-c"]
          args:
            - >-
              exec cogstereo eval --dataset middlebury --root /data/MiddEval3/trainingF
              --weights /weights/cogstereo-vitl.safetensors
              --results /results/run1 --shard "$JOB_COMPLETION_INDEX/8"
          env:
            - name: COGSTEREO_CACHE_DIR  # pipelines compiled once, by the first pod, for all
              value: /results/pipeline-cache
          resources:
            limits:
              nvidia.com/gpu: 1
          volumeMounts:
            - {name: data, mountPath: /data, readOnly: true}
            - {name: weights, mountPath: /weights, readOnly: true}
            - {name: results, mountPath: /results}
      volumes:
        - name: data
          persistentVolumeClaim: {claimName: stereo-datasets, readOnly: true}
        - name: weights
          persistentVolumeClaim: {claimName: cogstereo-weights, readOnly: true}
        - name: results
          persistentVolumeClaim: {claimName: cogstereo-results}
