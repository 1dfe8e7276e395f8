%YAML:1.0
---
schema_version: 1
cameras:
  - name: front
    image: "v0.png"
    width: 640
    height: 480
    K: [500, 0, 320, 0, 500, 240, 0, 0, 1]
    distortion: [0.01, -0.002, 0, 0, 0.0001]
    R: [1, 0, 0, 0, 1, 0, 0, 0, 1]
    t: [0, 0, 3]
  - width: 640
    height: 480
    K: [500, 0, 320, 0, 500, 240, 0, 0, 1]
    R: [0, 0, -1, 0, 1, 0, 1, 0, 0]
    t: [0, 0, 3]
