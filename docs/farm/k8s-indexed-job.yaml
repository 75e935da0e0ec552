# A Kubernetes Indexed Job that renders one frame range in shards: one pod per completion
# index. `completions` is the shard count and must equal --shard-count (Kubernetes gives each
# pod JOB_COMPLETION_INDEX but not the count). Frames go to a ReadWriteMany volume that all
# pods share; a pod that is evicted or fails is retried (backoffLimitPerIndex) and resumes.
#
#   kubectl apply -f docs/farm/k8s-indexed-job.yaml
#   kubectl wait --for=condition=complete job/kinema-render --timeout=24h
#   kubectl run report --rm -it --image=kinema:latest --overrides=... -- farm-report /work/frames
apiVersion: batch/v1
kind: Job
metadata:
  name: kinema-render
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  backoffLimitPerIndex: 3
  maxFailedIndexes: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: render
          image: kinema:latest
          args:
            - render
            - /work/scene.glb
            - --out
            - /work/frames/f.png
            - --frames
            - "0..240"
            - --mode
            - path
            - --spp
            - "64"
            - --size
            - 1920x1080
            - --shard
            - auto
            - --shard-count
            - "8"
            - --resume
          env:
            - name: RAYON_NUM_THREADS
              value: "2"
          resources:
            requests:
              cpu: "2"
              memory: 2Gi
            limits:
              memory: 4Gi
          volumeMounts:
            - name: work
              mountPath: /work
      volumes:
        - name: work
          persistentVolumeClaim:
            claimName: kinema-work
