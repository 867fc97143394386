apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: bridge-dynamics
spec:
  minAvailable: 1
  selector:
    matchLabels:
      app.kubernetes.io/name: bridge-dynamics
