# A large `coherence study` as a Kubernetes Indexed Job: pod K runs shard K of `completions`,
# writing into a shared volume; the merge runs after the Job completes:
#
#   kubectl apply -f deploy/k8s/study-job.yaml
#   kubectl wait --for=condition=complete job/coherence-study --timeout=2h
#   kubectl run coherence-merge --rm -i --image=coherence:latest --overrides=... \
#     -- coherence merge /data/shard-0 /data/shard-1 /data/shard-2 /data/shard-3 --out /data/study
#
# Keep `completions` and SHARDS in step: tests/deploy.rs in crates/cli runs every index
# locally and checks that the merge equals an unsharded run.
apiVersion: batch/v1
kind: Job
metadata:
  name: coherence-study
spec:
  completionMode: Indexed
  completions: 4
  parallelism: 4
  backoffLimit: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: study
          image: coherence:latest
          command: ["/bin/sh", "-c"]
          args:
            - >-
              coherence study --subjects "$SUBJECTS" --seed "$SEED"
              --shard "$JOB_COMPLETION_INDEX/$SHARDS" --out "/data/shard-$JOB_COMPLETION_INDEX"
          env:
            - name: SHARDS
              value: "4"
            - name: SUBJECTS
              value: "300"
            - name: SEED
              value: "1"
            - name: RAYON_NUM_THREADS
              value: "2"
          resources:
            requests:
              cpu: "2"
              memory: 2Gi
          volumeMounts:
            - name: data
              mountPath: /data
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: coherence-study-data
