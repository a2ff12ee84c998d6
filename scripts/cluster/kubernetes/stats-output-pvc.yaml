# The shared output volume of the shard pods and the merge (docs/CLUSTER.md): ReadWriteMany,
# so pods on different nodes write into one folder. Edit storageClassName to a class of your
# cluster that offers ReadWriteMany (NFS, CephFS, EFS, Filestore ...); skip this file if the
# claim exists. Shard files are small (about 80 bytes per frame: 16 MB for every RIO10 frame).
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: rio10-stats-out
spec:
  accessModes: ["ReadWriteMany"]
  storageClassName: nfs-client
  resources:
    requests:
      storage: 1Gi
