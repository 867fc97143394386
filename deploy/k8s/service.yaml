apiVersion: v1
kind: Service
metadata:
  name: bridge-dynamics
  labels:
    app.kubernetes.io/name: bridge-dynamics
spec:
  type: ClusterIP
  selector:
    app.kubernetes.io/name: bridge-dynamics
  ports:
    - name: http
      port: 80
      targetPort: http
      protocol: TCP
